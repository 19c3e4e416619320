"""Visualization layer: standalone meshcat HTML of robots and gaits. Reads results only."""

from hzdwalk.viz.gait_playback import orbit_playback, simulation_playback
from hzdwalk.viz.gait_view import GaitView, view_gait
from hzdwalk.viz.playback import read_commands, read_meta, show_html
from hzdwalk.viz.robot_scene import RobotScene

__all__ = [
    "GaitView",
    "RobotScene",
    "orbit_playback",
    "read_commands",
    "read_meta",
    "show_html",
    "simulation_playback",
    "view_gait",
]
