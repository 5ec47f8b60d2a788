"""cohab_viz: see it. The map, agents, resources and plans as markers; plots."""
