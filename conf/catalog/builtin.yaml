# null: the 14 built-in objects. A path to a catalog YAML (objects: [{name, kind, mesh, material, size_m}]) adds or replaces objects.
path: null
