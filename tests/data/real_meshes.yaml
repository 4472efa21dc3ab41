# The public shape models of ../shared/meshes (sources, units and real sizes in its README) as a user catalog:
# radar models in km get `units: km`; the printable spacecraft are scaled-down prints, so each gets its real span.
include_builtin: false
objects:
  - {name: bennu, kind: asteroid, mesh: ../../../shared/meshes/bennu_nolan2013_radar.obj, units: km}
  - {name: itokawa, kind: asteroid, mesh: ../../../shared/meshes/itokawa_radar_ostro2004.obj, units: km}
  - {name: castalia, kind: asteroid, mesh: ../../../shared/meshes/4769castalia.tab, units: km}
  - {name: kw4alpha, kind: asteroid, mesh: ../../../shared/meshes/kw4alpha_radar.obj, units: km}
  - {name: cassini, kind: satellite, mesh: ../../../shared/meshes/cassini_nasa_print.stl, span_m: 6.8 m}
  - {name: dawn, kind: satellite, mesh: ../../../shared/meshes/dawn_nasa_print.stl, span_m: 19.7 m}
  - {name: voyager, kind: satellite, mesh: ../../../shared/meshes/voyager_nasa_print.stl, span_m: 13 m}
  - {name: juno, kind: satellite, mesh: ../../../shared/meshes/juno_nasa_print.stl, span_m: 20 m}
  - {name: messenger, kind: satellite, mesh: ../../../shared/meshes/messenger_nasa_print.stl, span_m: 6 m}
  - {name: rosetta, kind: satellite, mesh: ../../../shared/meshes/rosetta_nasa_print.stl, span_m: 32 m}
