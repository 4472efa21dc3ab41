# null: the 14 built-in objects; novel: the held-out novelty objects (prlearn.catalog.novel).
# A path to a catalog YAML (objects: [{name, kind, mesh, units | span_m | diameter_m, material, regions}]) adds or
# replaces objects (prlearn.catalog.user_mesh; docs/meshes.md).
path: null
