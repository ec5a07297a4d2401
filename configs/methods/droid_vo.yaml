# DROID-VO: the dense engine, constant depth initialisation, no depth prior (the paper's
# "no depth prior" row), with the classical flow (OpenCV DIS refining the induced flow).
# Defaults live in methods/droid_vo.py (Config) and methods/vo/engine.py (EngineConfig).
method: droid_vo
conf: {}
