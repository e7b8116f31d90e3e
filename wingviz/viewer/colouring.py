"""What colours the wing: its laminates (as built), or a physical quantity on a colour scale.

``COLOUR_BY`` lists the choices: ``laminate`` (each distinct laminate its own colour, webs
and stringers theirs, damage blended towards red; :mod:`wingviz.viewer.geometry`), or per
element the wall ``thickness`` [mm] (covers, plates, webs), ``EI_eq`` and ``GJ_eq`` [N·m²]
(the element's midpoint section), ``damage`` (the stiffness a cover has lost, thickness-
weighted over its plies [%]), ``strain energy`` (the share of a mode's strain energy per
metre of span [%/m]) or ``tolerance`` (the damage-tolerance map,
:mod:`solver.studies.tolerance`: each cover, plate or web of each element takes the loss of
min(V_d, V_f) [%] of its worst ply, on a diverging scale centred on zero). A quantity
needs the scene cut into one piece per part and element (:func:`pieces`); :func:`colours`
gives each piece its colour and the :class:`Scale`, which :func:`colour_bar_html` and the
screenshots draw as a compact colour bar. The laminate colouring keeps one piece per part and
a legend that groups laminates by their stacking sequence (:func:`legend_rows`), so a wing
whose covers differ only in thickness lists two rows, not one per element.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from solver import BeamSection, BoxSection
from solver.structure.modes import element_strain_energy
from wingviz.text import format_int_list, html_text
from wingviz.viewer.geometry import COLORS, Part

__all__ = ["COLOUR_BY", "NEUTRAL", "Scale", "Piece", "choices", "pieces", "colours",
           "legend_rows", "legend_html", "colour_bar_html"]

COLOUR_BY = ("laminate", "thickness", "EI_eq", "GJ_eq", "damage", "strain energy", "tolerance")
"""What the wing can be coloured by."""

NEUTRAL = (205, 205, 205)
"""The colour of a piece the quantity does not apply to (a stringer's thickness, a web's
damage)."""

_SCALES = {     # title, unit, colour map, whether the scale starts at 0
    "thickness": ("wall thickness", "mm", "viridis", False),
    "EI_eq": ("bending stiffness EI_eq", "N·m²", "viridis", False),
    "GJ_eq": ("torsional stiffness GJ_eq", "N·m²", "viridis", False),
    "damage": ("stiffness lost (thickness-weighted over the plies)", "%", "YlOrRd", True),
    "strain energy": ("strain-energy density", "% of the total per m", "magma_r", True),
    "tolerance": ("speed lost to the worst ply of each laminate (min(V_d, V_f))", "%",
                  "RdBu_r", True),
}
LAMINATED = ("thickness", "damage", "tolerance")
"""The colourings that need laminates (a beam wing has none)."""
_STOPS = 9


@dataclass(frozen=True)
class Scale:
    """A colour scale: ``title`` and ``unit`` of the quantity, its range ``lo`` .. ``hi``,
    and the matplotlib colour map ``cmap``; ``partial``: some pieces have no value (they
    are drawn NEUTRAL)."""

    title: str
    unit: str
    lo: float
    hi: float
    cmap: str
    partial: bool = False

    def colour(self, value: float) -> tuple[int, int, int]:
        """The RGB colour of ``value`` (clipped to the range)."""
        from matplotlib import colormaps

        span = self.hi - self.lo
        t = 0.5 if span <= 0 else min(max((value - self.lo) / span, 0.0), 1.0)
        r, g, b, _ = colormaps[self.cmap](t)
        return round(255 * r), round(255 * g), round(255 * b)

    def stops(self, n: int = _STOPS) -> list[tuple[float, tuple[int, int, int]]]:
        """(fraction 0..1, colour) at ``n`` evenly spaced values, low to high."""
        return [(t, self.colour(self.lo + t * (self.hi - self.lo))) for t in np.linspace(0, 1, n)]


@dataclass(frozen=True, eq=False)
class Piece:
    """What one mesh handle of the scene draws: ``part``'s faces ``faces`` (F, 3) over its
    vertices ``vertices`` (V',) (indices into the part's; None: all of them), for
    ``element`` (0-based; None: the whole part). ``name``: its path below ``/wing``."""

    name: str
    part: Part
    element: int | None
    vertices: np.ndarray | None
    faces: np.ndarray


def choices(wing) -> tuple[str, ...]:
    """The COLOUR_BY entries that apply to ``wing``: thickness, damage and tolerance need
    laminates."""
    laminated = any(not isinstance(s.section, BeamSection) for s in wing.segments)
    return tuple(c for c in COLOUR_BY if laminated or c not in LAMINATED)


def pieces(parts, by_element: bool) -> list[Piece]:
    """One piece per part, or (``by_element``) one per part and element it covers."""
    out = []
    for part in parts:
        faces = np.asarray(part.mesh.faces)
        if not by_element or len(part.elements) == 1:
            name = part.name if not by_element else f"{part.name}-e{part.elements[0] + 1}"
            out.append(Piece(name, part, part.elements[0] if by_element else None, None, faces))
            continue
        for e in part.elements:
            vertices = np.flatnonzero(part.element == e)
            local = np.full(len(part.element), -1)
            local[vertices] = np.arange(len(vertices))
            mine = faces[(local[faces] >= 0).all(axis=1)]
            out.append(Piece(f"{part.name}-e{e + 1}", part, e, vertices, local[mine]))
    return out


def _cover_values(solved, quantity: str, part: Part, e: int) -> float | None:
    """Thickness [mm] or damage [%] of ``part`` at element ``e``; None if it has none."""
    sec = solved.wing.segments[int(solved.analysis.layout.segment[e])].section
    if quantity == "thickness" and part.component == "web" and isinstance(sec, BoxSection):
        web = sec.webs[int(part.name.rsplit("/", 1)[1]) - 1]
        return None if web is None else web.total_thickness * 1e3
    if part.laminate is None:
        return None
    t = np.array([p.thickness for p in part.laminate])
    if quantity == "thickness":
        return float(t.sum() * 1e3)
    lost = np.zeros_like(t) if part.lost is None else part.lost
    return float(100.0 * (t * lost).sum() / t.sum())


def _skin(part: Part) -> str | None:
    """The damage skin (:data:`~solver.model.SKINS`) a part is: a cover, a plate ("top") or
    web N; None for stringers and beams."""
    if part.component in ("top", "bottom"):
        return part.component
    if part.component == "plate":
        return "top"
    if part.component == "web":
        return f"web{part.name.rsplit('/', 1)[1]}"
    return None


def tolerance_values(tolerance, piece_list: list[Piece]) -> dict[str, float | None]:
    """Per piece (by name), the loss [%] of its worst ply in the map ``tolerance`` (None where
    the map has no site of that laminate and element)."""
    worst = tolerance.worst_by_laminate()
    out: dict[str, float | None] = {}
    for p in piece_list:
        skin = _skin(p.part)
        r = None if skin is None or p.element is None else worst.get((p.element + 1, skin))
        out[p.name] = None if r is None else 100.0 * r.loss
    return out


def _energy_density(solved, q) -> np.ndarray:
    """Per element, the share [%/m] of the strain energy of ``q`` per metre of its length."""
    a = solved.analysis
    U = element_strain_energy(a.model, q)
    total = U.sum()
    return 100.0 * U / (total if total > 0 else 1.0) / a.layout.length


def colours(solved, quantity: str, pieces_: list[Piece], q=None, about: str = "",
            tolerance=None) -> tuple[dict[str, tuple[int, int, int]], Scale | None]:
    """The colour of each of ``pieces_`` (by name) when the wing is coloured by ``quantity``,
    and its scale (None for ``laminate``). ``q`` (ndof,): the deflection whose strain energy
    is shown, ``about`` its name (for the scale's title); ``tolerance``: the damage-tolerance
    map of the wing (:class:`~solver.studies.tolerance.ToleranceMap`) for ``tolerance``."""
    if quantity == "laminate":
        return {p.name: p.part.color for p in pieces_}, None
    if quantity not in _SCALES:
        raise ValueError(f"unknown colouring {quantity!r}; choose one of {', '.join(COLOUR_BY)}")
    s = solved.analysis.sections
    per_element = {"EI_eq": np.asarray(s.EI_eq, float), "GJ_eq": np.asarray(s.GJ_eq, float)}
    if quantity == "strain energy":
        if q is None:
            raise ValueError("strain energy needs a mode to show (the wing has no modes)")
        per_element["strain energy"] = _energy_density(solved, q)
    if quantity == "tolerance" and tolerance is None:
        raise ValueError("the damage-tolerance map has not been computed")
    if any(p.element is None for p in pieces_):
        raise ValueError("colouring by a quantity needs one piece per element")
    values: dict[str, float | None] = {}
    if quantity == "tolerance":
        values = tolerance_values(tolerance, pieces_)
    else:
        for p in pieces_:
            e = int(p.element)  # type: ignore[arg-type]
            values[p.name] = (float(per_element[quantity][e]) if quantity in per_element
                              else _cover_values(solved, quantity, p.part, e))
    seen = [v for v in values.values() if v is not None]
    title, unit, cmap, from_zero = _SCALES[quantity]
    lo = 0.0 if from_zero else (min(seen) if seen else 0.0)
    hi = max(seen) if seen else 1.0
    if from_zero and hi <= 0:
        hi = 1.0
    if quantity == "tolerance":            # diverging: centred on zero change
        hi = max((abs(v) for v in seen), default=0.0) or 1.0
        lo = -hi
    if about and quantity == "strain energy":
        title = f"{title} — {about}"
    scale = Scale(title, unit, lo, hi, cmap,
                  partial=len(seen) < len(values))
    return {n: NEUTRAL if v is None else scale.colour(v) for n, v in values.items()}, scale


# ----------------------------------------------------------------------------- legends

def _stacking(part: Part) -> str:
    assert part.laminate is not None
    angles = [f"{np.degrees(p.angle):.4g}" for p in part.laminate]
    text = "/".join(angles[:8]) + ("/…" if len(angles) > 8 else "")
    return f"[{text}]"


_TITLES = {"top": "Top cover", "bottom": "Bottom cover", "plate": "Plate"}


def legend_rows(parts) -> list[tuple[str, tuple[tuple[int, int, int], ...]]]:
    """The laminate colouring's legend: (label, colours) rows. Undamaged covers (or plates)
    of one stacking sequence share a row, with the thickness range and a swatch per laminate;
    each damaged cover has its own row; all webs one row, all stringers one. A beam wing has
    no covers: its rows are empty (the scene names its axes instead)."""
    groups: dict[tuple, list[Part]] = {}
    for p in parts:
        if p.component == "beam":
            continue
        if p.laminate is None:
            key: tuple = (p.component,)
        elif p.lost is not None and p.lost.max() > 0:
            key = (p.component, p.name)
        else:
            key = (p.component, _stacking(p), tuple(pl.material.name for pl in p.laminate))
        groups.setdefault(key, []).append(p)
    rows = []
    for key, group in groups.items():
        first = group[0]
        colours_ = tuple(dict.fromkeys(p.color for p in group))
        if first.laminate is None:
            rows.append(({"web": "Webs", "stringer": "Stringers"}.get(first.component,
                                                                       first.component),
                         colours_[:1]))
            continue
        elements = sorted(e for p in group for e in p.elements)
        where = f"element{'s' if len(elements) > 1 else ''} {format_int_list(e + 1 for e in elements)}"
        if len(key) == 2:                               # a damaged cover
            rows.append((first.label, colours_))
            continue
        t = [sum(pl.thickness for pl in p.laminate or ()) * 1e3 for p in group]
        thick = f"{t[0]:.3g} mm" if len(set(np.round(t, 6))) == 1 else \
            f"{max(t):.3g}–{min(t):.3g} mm"
        plural = "s" if len(group) > 1 else ""
        rows.append((f"{_TITLES.get(first.component, first.component)}{plural} "
                     f"{_stacking(first)} {len(first.laminate)} plies, {thick}, {where}",
                     colours_))
    return rows


def _swatch(rgb) -> str:
    r, g, b = rgb
    return (f'<span style="flex:none;width:11px;height:14px;background:rgb({r},{g},{b});'
            f'border:1px solid #555;margin-right:1px"></span>')


def legend_html(parts) -> str:
    """The Legend folder's HTML for the laminate colouring: :func:`legend_rows` with their
    swatches, and the damage colour (a beam wing: what its lines are)."""
    rows = []
    for label, cols in legend_rows(parts):
        rows.append('<div style="display:flex;align-items:center;margin:2px 0;font-size:0.8em">'
                    + "".join(_swatch(c) for c in cols[:16])
                    + f'<span style="margin-left:5px">{html_text(label)}</span></div>')
    if not rows:
        return ('<div style="font-size:0.8em">Beam sections (given EI, GJ): no covers to '
                'colour. The lines on the wing are its elastic and mass axes.</div>')
    r, g, b = COLORS["damage"]
    rows.append(f'<div style="font-size:0.8em;margin-top:4px">Damaged covers blend towards '
                f'<span style="color:rgb({r},{g},{b});font-weight:bold">red</span>, more '
                f'for a larger stiffness loss.</div>')
    return "".join(rows)


def colour_bar_html(scale: Scale) -> str:
    """A compact colour bar of ``scale``: a gradient, its ends and middle with the unit."""
    stops = ", ".join(f"rgb({r},{g},{b}) {100 * t:.0f}%" for t, (r, g, b) in scale.stops())
    mid = (scale.lo + scale.hi) / 2
    ticks = "".join(f'<span>{v:.4g}</span>' for v in (scale.lo, mid, scale.hi))
    neutral = "rgb({},{},{})".format(*NEUTRAL)
    note = (f'<div style="margin-top:3px;color:#555"><span style="display:inline-block;'
            f'width:10px;height:10px;background:{neutral};border:1px solid #555"></span> '
            f'does not apply</div>') if scale.partial else ""
    return (f'<div style="font-size:0.8em">'
            f'<div style="font-weight:bold;margin-bottom:3px">{html_text(scale.title)} '
            f'[{html_text(scale.unit)}]</div>'
            f'<div style="height:12px;border:1px solid #555;background:linear-gradient('
            f'to right, {stops})"></div>'
            f'<div style="display:flex;justify-content:space-between">{ticks}</div>'
            f'{note}</div>')
