target_sources(s2c_training PRIVATE gae.cpp agent.cpp update.cpp pool.cpp filter_hook.cpp trainer.cpp
                                    checkpointing.cpp)
