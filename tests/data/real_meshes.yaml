# Public shape models as a user catalog, for the tests and studies that try the package on real meshes. The files
# are not in this repository: the tests look for them in ../shared/meshes beside the checkout and skip without them.
# Where they come from (public repositories): Bennu's radar model (Nolan et al. 2013) from nasa/NASA-3D-Resources;
# the radar models of Itokawa (Ostro et al. 2004) and Castalia (Hudson & Ostro 1994, PDS .tab) from
# skulumani/asteroid_dumbbell; 1999 KW4 Alpha from bbercovici/SBGAT; the NASA 3D-printing models of Cassini, Dawn,
# Voyager, Juno, MESSENGER and Rosetta from va3c/nasa-samples. Units as stored: radar models in km, prints in mm.
# The same catalog entries work with any copy of those files: edit the mesh paths.
# Radar models in km get `units: km`. The printable spacecraft are scaled-down prints (thin antennas and booms
# thickened): a print whose longest dimension is a published size gets that span; Cassini and Voyager, whose
# longest dimensions are booms, get the length of one print millimetre, from the 4 m antenna (24 mm) and 6.8 m
# height (38 mm) of Cassini and the 3.66 m antenna (20 mm) of Voyager. MESSENGER's 6 m is approximate.
# Materials by part where a built-in namesake has the same parts: its antenna, bus, probe, RTGs, booms and
# wings get the materials prlearn.catalog.satellites gives them (boxes in metres about the centre of mass).
include_builtin: false
objects:
  - {name: bennu, kind: asteroid, mesh: ../../../shared/meshes/bennu_nolan2013_radar.obj, units: km}
  - {name: itokawa, kind: asteroid, mesh: ../../../shared/meshes/itokawa_radar_ostro2004.obj, units: km}
  - {name: castalia, kind: asteroid, mesh: ../../../shared/meshes/4769castalia.tab, units: km}
  - {name: kw4alpha, kind: asteroid, mesh: ../../../shared/meshes/kw4alpha_radar.obj, units: km}
  - {name: cassini, kind: satellite, mesh: ../../../shared/meshes/cassini_nasa_print.stl, units: 0.17 m, material: mli_foil,
     regions: [{material: dish, box_m: [[-2.2, -3.0, 1.5], [2.2, 1.4, 2.4]]},           # the 4 m antenna on top
               {material: white_paint, box_m: [[0.95, -2.2, -2.65], [1.9, 0.6, 0.15]]},  # the Huygens probe
               {material: metal, box_m: [[-0.4, 0.85, 0.7], [0.4, 10.4, 1.4]]},          # the magnetometer boom
               {material: black_paint, box_m: [[-2.1, -0.6, -2.35], [-0.7, 0.7, -1.85]]},  # the three RTGs
               {material: black_paint, box_m: [[-0.5, 0.15, -2.35], [0.5, 1.3, -1.85]]},
               {material: black_paint, box_m: [[-0.5, -2.9, -2.35], [0.5, -1.75, -1.85]]}]}
  - {name: dawn, kind: satellite, mesh: ../../../shared/meshes/dawn_nasa_print.stl, span_m: 19.7 m, material: mli_foil,
     regions: [{material: solar_cell, beyond_m: 1.6}]}   # the wings, beyond the 1.6 x 1.3 x 1.8 m bus
  - {name: voyager, kind: satellite, mesh: ../../../shared/meshes/voyager_nasa_print.stl, units: 0.183 m, material: metal,
     regions: [{material: dish, box_m: [[-2.2, -1.6, -0.3], [2.2, 2.75, 0.7]]},           # the 3.66 m antenna
               {material: mli_foil, box_m: [[-1.1, -0.55, -1.5], [1.1, 1.75, -0.24]]},    # the bus and its tank
               {material: black_paint, box_m: [[-0.45, -4.45, -1.5], [0.45, -2.3, -0.45]]},  # the RTGs
               {material: black_paint, box_m: [[-0.45, 3.9, -1.45], [0.45, 5.2, 0.2]]}]}     # the scan platform
  - {name: juno, kind: satellite, mesh: ../../../shared/meshes/juno_nasa_print.stl, span_m: 20 m, material: mli_foil,
     regions: [{material: solar_cell, beyond_m: 2.5}]}
  - {name: messenger, kind: satellite, mesh: ../../../shared/meshes/messenger_nasa_print.stl, span_m: 6 m}
  - {name: rosetta, kind: satellite, mesh: ../../../shared/meshes/rosetta_nasa_print.stl, span_m: 32 m, material: mli_foil,
     regions: [{material: solar_cell, beyond_m: 3.0}]}
