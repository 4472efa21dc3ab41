# Shared by every script: where datasets live and where runs write their outputs.
renders: ${hydra:runtime.cwd}/renders
outputs: ${hydra:runtime.cwd}/outputs
