"""cohab_bringup: launch files, configuration, scenarios and graph tools."""
