# PyBullet physics with the khepera_real profile (wheel mismatch, axle error, motor lag,
# ultrasonic noise and dropouts, drawn from the job's seed): the stand-in for the real robot.
backend: pybullet
profile: khepera_real
