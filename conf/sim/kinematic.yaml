# Exact differential-drive kinematics (the backend tuning always uses).
backend: kinematic
profile: ideal
