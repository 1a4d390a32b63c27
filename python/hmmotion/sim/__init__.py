"""MuJoCo simulation of hmmotion robots: scenes from the same URDF as the robot layer and a torque runner."""
from hmmotion.sim.scene import Board, Scene, SceneOptions, Table, build_scene, robot_scene, urdf_for_mujoco
from hmmotion.sim.runner import GravityPressController, Recording, run
from hmmotion.sim.rendering import rendering_available

__all__ = ["Board", "Scene", "SceneOptions", "Table", "build_scene", "robot_scene", "urdf_for_mujoco",
           "GravityPressController", "Recording", "run", "rendering_available"]
