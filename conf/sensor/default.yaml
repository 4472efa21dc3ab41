# Sensor settings applied to every rendering (prlearn.render.sensor); each writes a folder of 16-bit PNGs.
crisp:
  psf_sigma_px: 0.5
  full_well_e: 20000.0
  read_noise_e: 15.0
  bias_dn: 100.0
  bits: 16
  exposure: auto
  peak_fraction: 0.7
blurry:
  psf_sigma_px: 1.5
  full_well_e: 20000.0
  read_noise_e: 15.0
  bias_dn: 100.0
  bits: 16
  exposure: auto
  peak_fraction: 0.7
