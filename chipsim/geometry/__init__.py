"""Geometry: CSG shapes and their JSON, a leaf package (it imports nothing of ChipSim but
``chipsim.errors``) that the generator (sampling bodies) and the solvers (rigid surfaces) share.

- ``chipsim.geometry.shapes``: the shapes (``Box``, ``Wedge``, ``Union``, ``Rotate``, ...);
- ``chipsim.geometry.csg_json``: ``shape_from_json`` / ``shape_to_json``, the JSON trees of the
  project files' ``bodies[].geometry`` and of the state file's ``/bodies``.

``chipsim.generator.geometry`` and ``chipsim.generator.csg_json`` are the same modules under
their old names.
"""

from chipsim.geometry.csg_json import shape_from_json, shape_to_json
from chipsim.geometry.shapes import Shape

__all__ = ["Shape", "shape_from_json", "shape_to_json"]
