# sim_server/driver: the path follower (pure geometry on a track).
target_link_libraries(${test_target} PRIVATE tunesim_driver tunesim_physics)
