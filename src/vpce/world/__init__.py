"""The robot's world: arenas and their free space, exploration, rendering, probe poses."""
