# The paper tables' cells: 5 episodes from jittered starts (up to 5 cm, 10 degrees) with 1 cm
# ultrasonic noise, drawn from the job's seed; each cell is their mean and spread.
count: 5
jitter_cm: 5.0
jitter_deg: 10.0
noise_sd_cm: 1.0
