"""The commands: every key=value CLI and the Hydra app of `python -m snake_dqn.train`; the top of the
package beside snake_dqn.report (nothing imports either)."""
