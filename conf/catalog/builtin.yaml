# null: the 14 built-in objects; novel: the held-out novelty objects (prlearn.catalog.novel).
# A path to a catalog YAML (objects: [{name, kind, mesh, material, size_m}]) adds or replaces objects.
path: null
