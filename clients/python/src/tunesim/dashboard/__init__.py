"""tunesim-dashboard: a web page over the bus for tuning a running tunesim-server (live plots,
frames, sliders for every designer parameter, clock controls, the replay timeline). A client
process like the CLI; the daemon stays headless. Entry point: ``tunesim.dashboard.app:main``."""
