"""The imitator watches (the paper's Fig. 1): states and actions recognised from the camera.
"""
