"""MCA scenes that several tests share."""

from __future__ import annotations


def pushed_block(dim: int = 2, model: str = "seed", speed: float = 5.0, mu: float = 0.3,
                 tool_x: float = -0.00406) -> dict:
    """A free 6 mm steel block (no gravity) pushed by a fixed MCA tool moving at ``speed``
    along +x and ``0.3 speed`` downwards, Coulomb ``mu`` between them."""
    return {"sceneType": "MCA_BODIES", "dimension": dim, "maxSimulationTime": 1.0,
            "mcaPairModel": model, "dryFriction": mu,
            "gravityTable": [{"material": "Steel", "value": 0.0},
                             {"material": "Tool", "value": 0.0}],
            "sampleDistanceTable": [{"material": "Steel", "value": 0.001},
                                    {"material": "Tool", "value": 0.001}],
            "shearModulusTable": [{"material": "Steel", "value": 79.3e9}],
            "bodies": [
                {"name": "block", "material": "Steel",
                 "geometry": {"box": {"center": [0, 0, 0], "size": [0.006, 0.006, 0.006]}}},
                {"name": "pusher", "material": "Tool", "fixed": True,
                 "velocity": [speed, -0.3 * speed, 0],
                 "geometry": {"box": {"center": [tool_x, 0.001, 0],
                                      "size": [0.002, 0.004, 0.006]}}}]}
