"""The kernels' warm-up stamp: the test session leaves the warm-up out only when one finished for
exactly these kernel sources, numba and Python versions and kinds (snake_dqn.apps.warm)."""

import json
import shutil

from snake_dqn.apps import warm


def test_a_finished_warm_up_leaves_the_stamp_that_is_warm_compares(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))  # the stamp's folder, not numba's
    assert warm.stamp_path() == tmp_path / "cache" / "snake_dqn_kernels_warm.json"
    assert not warm.is_warm()  # no stamp yet
    monkeypatch.setattr(warm, "KINDS", [[]])  # one kind: what main writes, not how long it takes
    warm.main()
    assert json.loads(warm.stamp_path().read_text()) == warm.stamp()
    assert warm.is_warm()
    monkeypatch.setattr(warm, "KINDS", [[], ["agent.hidden=[20]"]])  # a kind it never compiled
    assert not warm.is_warm()


def test_a_changed_kernel_source_or_numba_is_not_warm(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    package = tmp_path / "package"
    for name in warm.KERNEL_MODULES:
        (package / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(warm._PACKAGE / name, package / name)
    monkeypatch.setattr(warm, "_PACKAGE", package)
    warm.stamp_path().parent.mkdir(parents=True)
    warm.stamp_path().write_text(json.dumps(warm.stamp()))
    assert warm.is_warm()
    kernels = package / warm.KERNEL_MODULES[1]
    kernels.write_text(kernels.read_text() + "\n# an edit\n")
    assert not warm.is_warm()
    kernels.write_text(kernels.read_text().removesuffix("\n# an edit\n"))
    assert warm.is_warm()
    stamp = warm.stamp() | {"numba": "0.0.1"}
    warm.stamp_path().write_text(json.dumps(stamp))
    assert not warm.is_warm()
    warm.stamp_path().write_text("{not json")
    assert not warm.is_warm()
