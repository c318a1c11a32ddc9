"""The plotter's third chart shows a chosen quantity (issue 16): max temperature over the free
particles of an SPH solid cutting scene, titled with its unit, from the step it was chosen on."""

from __future__ import annotations

import numpy as np
from gui_helpers import ROOT, run_steps, wait_loaded

OXLEY = ROOT / "projects" / "cutting" / "aisi1045_oxley.json"
TITLE = "max temperature [K]"


def test_chosen_max_temperature_is_the_max_over_the_free_particles(qtbot, window, tmp_path):
    wait_loaded(qtbot, window, OXLEY)
    window.show_plotter.setChecked(True)
    plotter = window.plotter
    box = window.plot_quantity
    assert box.itemText(0) == "max speed [m/s]" and plotter.quantity == "max_speed"
    index = box.findText(TITLE)
    assert index >= 0, [box.itemText(k) for k in range(box.count())]
    run_steps(qtbot, window, 2)
    before = list(plotter.series["time"])
    energy_before = list(plotter.series["kinetic"])
    box.setCurrentIndex(index)
    assert plotter.quantity == "max_temperature" and plotter.quantity_title == TITLE

    snapshots = []
    for _ in range(3):
        snapshots.append(run_steps(qtbot, window, 2))
    s = plotter.series
    # the other charts keep their history; the chosen one starts at the next snapshot
    assert s["time"][:len(before)] == before and s["kinetic"][:len(before)] == energy_before
    assert all(np.isnan(s["max_temperature"][:len(before)]))
    times = s["time"]
    for snap in snapshots:
        k = times.index(snap.time)
        free = ~np.asarray(snap.fixed, bool)
        expected = float(np.max(np.asarray(snap.fields["temperature"])[free]))
        assert s["max_temperature"][k] == expected
    assert np.isfinite(s["max_temperature"][len(before):]).all()

    plotter.grab()
    assert plotter.axes[TITLE] is not None                  # drawn under its title
    t0, t1 = plotter.axes[TITLE]
    assert t0 > before[-1] and t1 == snapshots[-1].time     # from the choice on
    assert plotter.axes["energy per depth [J/m]" if snapshots[-1].dim == 2
                        else "energy [J]"][0] == 0.0        # the energies from t = 0

    path = tmp_path / "series.csv"
    plotter.to_csv(path)
    head, *rows = path.read_text().splitlines()
    col = head.split(",").index("max_temperature")
    assert float(rows[-1].split(",")[col]) == float(f"{s['max_temperature'][-1]:.10g}")
