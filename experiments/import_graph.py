"""The package's import graph, deferred imports included: every edge between snake_dqn's folders and
top-level modules, and every cycle between modules.

    python experiments/import_graph.py [--modules]

Reads the source with `ast` (nothing is imported), so an import inside a function counts as much as
one at the top of a file. Prints the edges between the package's units (a folder such as dqn/, or a
top-level module), then each cycle between modules (the strongly connected components of the graph
with more than one module), and exits 1 when there is one.
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections import defaultdict
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "snake_dqn"


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path, modules: set[str]) -> set[str]:
    """The package's modules that `path` imports anywhere in its source."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                prefix = ".".join(base + ([node.module] if node.module else []))
            else:
                prefix = node.module or ""
            # `from .x import y` imports the module x.y when there is one, else x (as grimp counts it)
            targets = [f"{prefix}.{a.name}" for a in node.names]
            targets = [t if t in modules else prefix for t in targets]
        else:
            continue
        for target in targets:
            while target and target not in modules:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def graph() -> dict[str, set[str]]:
    paths = sorted(PACKAGE.rglob("*.py"))
    modules = {module_name(p) for p in paths}
    return {module_name(p): imports_of(p, modules) for p in paths}


def unit(module: str) -> str:
    """A module's unit: its folder under snake_dqn (dqn/, envs/, ...) or the top-level module itself."""
    parts = module.split(".")
    if len(parts) == 1:
        return "snake_dqn (__init__)"
    if (PACKAGE / parts[1]).is_dir():
        return parts[1] + "/"
    return parts[1]


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan's algorithm)."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    sys.setrecursionlimit(10000)
    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modules", action="store_true", help="print module-to-module edges too")
    args = parser.parse_args()
    edges = graph()
    between = defaultdict(set)
    for source, targets in edges.items():
        for target in targets:
            if unit(source) != unit(target):
                between[unit(source)].add(unit(target))
    print(f"# import graph of snake_dqn: {len(edges)} modules, deferred imports included\n")
    print("## units and what each imports\n")
    for source in sorted(between):
        print(f"- {source} -> {', '.join(sorted(between[source]))}")
    if args.modules:
        print("\n## modules\n")
        for source in sorted(edges):
            if edges[source]:
                print(f"- {source} -> {', '.join(sorted(edges[source]))}")
    found = cycles(edges)
    print(f"\n## cycles between modules: {len(found)}\n")
    for component in found:
        print(f"- {len(component)} modules: {', '.join(component)}")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
