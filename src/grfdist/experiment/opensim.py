"""A predicted split as OpenSim external loads: a ``.mot`` storage file with one column
group per foot and an ExternalLoads ``.xml`` that applies each group to its body, so
OpenSim's inverse dynamics can take the predicted per-foot wrenches directly.

Columns of foot k (prefix ``<side>_``, ``side`` = ``r`` / ``l`` for bodies named
``*_r`` / ``*_l``, else the contact name): ``<side>_ground_force_v{x,y,z}`` the force
the ground exerts on the foot [N], ``<side>_ground_force_p{x,y,z}`` its point of
application (the CoP) [m], ``<side>_ground_torque_{x,y,z}`` the free moment at that
point [N m], all in OpenSim's ground frame, the frame the ExternalForce names as
``force_expressed_in_body`` / ``point_expressed_in_body`` = ``ground``.

Frame: vectors are written in the laboratory frame ``frame`` (a spec of
:mod:`grfdist.human.recordings.lab_frames`, the laboratory axes that became grfdist's z-up axes),
``v_lab = R^T v_grfdist``. Recorded trials use their own laboratory frame; generated
gaits use OpenSim's ground frame (X forward, Y up, Z right): ``("x", "-z", "y")``.
A swing foot has zero force and moment; its point is the sole centre.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np

from ..human.recordings.lab_frames import frame_matrix

__all__ = ["OPENSIM_FRAME", "column_prefix", "file_stem", "write_external_loads", "write_loads", "write_mot",
           "write_split"]

#: OpenSim's ground frame (X forward, Y up, Z right) as a frame spec
OPENSIM_FRAME = ("x", "-z", "y")


def column_prefix(body: str, contact: str) -> str:
    """``r_`` / ``l_`` for a body named ``*_r`` / ``*_l``, else ``<contact>_``."""
    for suffix in ("_r", "_l"):
        if body.endswith(suffix):
            return suffix[1:] + "_"
    return f"{contact}_"


def file_stem(*parts: str) -> str:
    """A file name from ``parts`` joined by ``_``, characters other than letters,
    digits, ``.``, ``-`` and ``=`` replaced by ``_``."""
    import re
    return re.sub(r"[^A-Za-z0-9.=-]+", "_", "_".join(parts)).strip("_")


def write_mot(path, time, columns: dict, name: str | None = None) -> Path:
    """An OpenSim storage file: header (name, version, nRows, nColumns, inDegrees,
    endheader), a tab-separated label line starting with ``time``, then one row per
    sample (12 significant digits). ``columns``: label -> (T,) values."""
    path = Path(path)
    time = np.asarray(time, float)
    labels = list(columns)
    data = np.column_stack([time] + [np.asarray(columns[c], float) for c in labels])
    if not np.isfinite(data).all():
        row, col = np.argwhere(~np.isfinite(data))[0]
        raise ValueError(f"{path.name}: column {(['time'] + labels)[col]!r} is not finite at row {row}")
    header = [name or path.stem, "version=1", f"nRows={data.shape[0]}",
              f"nColumns={data.shape[1]}", "inDegrees=no", "endheader",
              "\t".join(["time"] + labels)]
    rows = ["\t".join(f"{v:.12g}" for v in row) for row in data]
    path.write_text("\n".join(header + rows) + "\n")
    return path


def write_external_loads(path, datafile: str, forces: list[tuple[str, str, str]]) -> Path:
    """An OpenSim ExternalLoads file: per ``(name, body, prefix)`` one ExternalForce
    applied to ``body`` with force / point / torque identifiers ``<prefix>ground_force_v``,
    ``<prefix>ground_force_p``, ``<prefix>ground_torque_``, expressed in ``ground``;
    ``datafile`` the ``.mot`` it reads (relative to the xml)."""
    path = Path(path)
    items = []
    for name, body, prefix in forces:
        items.append(
            f'\t\t\t<ExternalForce name="{escape(name)}">\n'
            f"\t\t\t\t<applied_to_body>{escape(body)}</applied_to_body>\n"
            "\t\t\t\t<force_expressed_in_body>ground</force_expressed_in_body>\n"
            "\t\t\t\t<point_expressed_in_body>ground</point_expressed_in_body>\n"
            f"\t\t\t\t<force_identifier>{prefix}ground_force_v</force_identifier>\n"
            f"\t\t\t\t<point_identifier>{prefix}ground_force_p</point_identifier>\n"
            f"\t\t\t\t<torque_identifier>{prefix}ground_torque_</torque_identifier>\n"
            "\t\t\t</ExternalForce>\n")
    path.write_text(
        '<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000">\n'
        '\t<ExternalLoads name="externalloads">\n\t\t<objects>\n' + "".join(items)
        + "\t\t</objects>\n\t\t<groups />\n"
        f"\t\t<datafile>{escape(datafile)}</datafile>\n"
        "\t</ExternalLoads>\n</OpenSimDocument>\n")
    return path


def write_split(folder, stem: str, problem, solution, bodies: dict, frame=OPENSIM_FRAME
                ) -> tuple[Path, Path]:
    """Write ``<stem>.mot`` and ``<stem>.xml`` into ``folder`` for ``solution`` of
    ``problem``; ``bodies`` maps each contact name to its OpenSim body. Returns the
    two paths."""
    cops = np.where(np.isfinite(solution.cops), solution.cops, problem.contact_positions)
    return write_loads(folder, stem, problem.time, problem.names, np.nan_to_num(solution.forces),
                       cops, np.nan_to_num(solution.moments), bodies, frame)


def write_loads(folder, stem: str, time, names, forces, points, torques, bodies: dict,
                frame=OPENSIM_FRAME) -> tuple[Path, Path]:
    """Write ``<stem>.mot`` / ``<stem>.xml`` into ``folder`` for per-contact loads in
    grfdist's frame: ``forces``, ``points``, ``torques`` (T, N, 3) of the contacts
    ``names`` at ``time`` (T,); ``bodies`` maps each contact name to its OpenSim body.
    Returns the two paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    missing = [n for n in names if n not in bodies]
    if missing:
        raise ValueError(f"output.opensim_bodies has no body for contact(s) {missing}; "
                         f"it maps {dict(bodies)}")
    prefixes = [column_prefix(bodies[c], c) for c in names]
    if len(set(prefixes)) != len(prefixes):
        raise ValueError(f"output.opensim_bodies {dict(bodies)} gives two contacts the same "
                         f"column prefix {prefixes}")
    to_lab = frame_matrix(frame).T  # v_lab = R^T v_grfdist
    columns: dict = {}
    items = []
    for k, contact in enumerate(names):
        prefix = prefixes[k]
        for label, values in (("ground_force_v", forces), ("ground_force_p", points),
                              ("ground_torque_", torques)):
            lab = np.asarray(values, float)[:, k] @ to_lab.T
            for i, axis in enumerate("xyz"):
                columns[f"{prefix}{label}{axis}"] = lab[:, i]
        items.append((f"{prefix}foot", bodies[contact], prefix))
    mot = write_mot(folder / f"{stem}.mot", time, columns)
    xml = write_external_loads(folder / f"{stem}.xml", mot.name, items)
    return mot, xml
