"""The width ratios of the body model (``data.settings.medial_widths``) measured on a
laboratory's own trials: for every marker file under a folder, each leg's or arm's ratio
of median marker widths where both markers are recorded
(:func:`grfdist.human.body.medial_widths.trial_width_ratios`), then the median over them.

    python experiments/medial_widths.py --data /work/shared/gait
    python experiments/medial_widths.py --data /data/mylab --config mylab.yaml

Prints per ratio the number of legs or arms, the median, the quartiles and the shipped
default, then the ``medial_widths`` mapping to put under ``data.settings``. The marker
names are those of ``data.settings.body_markers`` of ``--config`` (default: the shipped
preset's); ``.trc`` files only.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from grfdist.experiment.config import load_config
from grfdist.human.body.medial_widths import MedialWidths, trial_width_ratios
from grfdist.human.recordings.readers import read_trc
from grfdist.human.recordings.settings import LabSettings
from grfdist.human.validation import default_data_dir


def measure(folder: Path, settings: LabSettings) -> dict[str, list[float]]:
    """Every leg's or arm's ratios over the ``.trc`` files under ``folder``."""
    found: dict[str, list[float]] = {key: [] for key in MedialWidths.model_fields}
    for path in sorted(folder.rglob("*.trc")):
        for key, ratios in trial_width_ratios(read_trc(path).positions, settings.body_markers).items():
            found[key].extend(ratios)
    return found


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path, default=None, help="folder of the marker files")
    parser.add_argument("--config", type=Path, default=None,
                        help="a configuration whose data.settings name the markers")
    args = parser.parse_args(argv)
    data = args.data or default_data_dir()
    if data is None or not data.is_dir():
        print("no marker folder: give --data or set GRFDIST_GAIT_DATA", file=sys.stderr)
        return 2
    settings = load_config(args.config)[0].data.lab_settings() if args.config else LabSettings()
    found = measure(data, settings)
    defaults = MedialWidths()
    print(f"{'ratio':16s} {'n':>3s} {'median':>7s} {'q25':>6s} {'q75':>6s} {'default':>8s}")
    for key, ratios in found.items():
        q25, q50, q75 = np.percentile(ratios, [25, 50, 75]) if ratios else (np.nan,) * 3
        print(f"{key:16s} {len(ratios):3d} {q50:7.3f} {q25:6.3f} {q75:6.3f} {getattr(defaults, key):8.2f}")
    measured = {k: round(float(np.median(v)), 2) for k, v in found.items() if v}
    print("data.settings:\n  medial_widths: {" + ", ".join(f"{k}: {v}" for k, v in measured.items()) + "}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
