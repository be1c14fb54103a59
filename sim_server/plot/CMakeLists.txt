# tunesim_plot: the gnuplot runner that tunesim-eval --plot and tunesim-tune --plot share.
add_library(tunesim_plot STATIC gnuplot_runner.cpp)
target_include_directories(tunesim_plot PUBLIC ${CMAKE_SOURCE_DIR})
