"""DQN variants as plugins on the torch engine: each one module (a snake_dqn.dqn.torch_engine.TorchLearner
subclass) and one conf file (conf/variant/), chosen by `agent.learner._target_`; nothing else of the
package is edited to add one."""
