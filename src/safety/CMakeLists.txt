rampmerge_add_module(safety SOURCES rss.cpp shield.cpp DEPS rampmerge_policy)
