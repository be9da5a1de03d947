# A toy engine registered by its test alone (EngineRegistry::add): the registry needs no edit
# elsewhere for an engine to run.
jamscale_add_boost_test(NAME sim_toy_engine_test SOURCES toy_engine_test.cpp toy_engine.cpp
                        LIBS jamscale_sim_app LABELS unit)
