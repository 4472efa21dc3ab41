# Narrow-angle navigation camera, 64 x 64 window (OpenCV pinhole; fx = focal / pitch = 10000 px, FOV 0.37 deg).
width: 64
height: 64
focal_length_m: 0.1
pixel_pitch_m: 10.0e-6
