"""Kinematics and motion generation (section IV-C of the paper). Agent side: never imports the simulator."""
