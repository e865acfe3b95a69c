"""The robot descriptions, installed as the data package `nsimp_drake.models`.

This folder is the ROS-style package `nsimp_models` (see package.xml and README.md). It
stays at the top of the repository; pyproject.toml maps it into the wheel so that
`nsimp_drake.arms.model_file` finds it with importlib.resources, installed or not.
"""
