# PyBullet physics, the nominal robot: 240 Hz physics under the 10 Hz control step.
backend: pybullet
profile: ideal
