target_sources(s2c_training PRIVATE registry.cpp s2c/s2c.cpp et/et.cpp nom/nom.cpp lag/lag.cpp
                                    cpo/cpo.cpp cpo/cpo_step.cpp)
