"""The cartoon FAH-format generator: flat procedurally assembled tools with a disc-and-sticks
"hand" whose fingertips are drawn on the ground-truth contacts. A test helper: it makes
the learning tests' tiny datasets in seconds and regenerates the held-out split of
``tests/fixtures/checkpoints/cmka_synthetic_reference.pt``. The data to learn the cell
from is ``mka-sim-fah`` (``mka_sim.sim_fah``).

Modules:

- :mod:`.fah_writer` — writing a dataset in the FAH folder layout.
- :mod:`.render` — rasterising one scene: background, lighting, a posed tool with textured
  parts, optionally a hand.
- :mod:`.tool_templates` — tools assembled from parts, in a canonical tool frame, with the
  contact points of each task.
"""
