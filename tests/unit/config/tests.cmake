# The TOML readers of sim_server/config: tuning and manoeuvre files (a manoeuvre is also run once
# to see a bad start refused, hence study and driver).
target_link_libraries(${test_target} PRIVATE tunesim_config tunesim_tuning tunesim_study tunesim_driver nlohmann_json::nlohmann_json)
