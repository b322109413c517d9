wheel_radius_m: 0.1
wheel_base_m: 0.4
ticks_per_rev: 4096
