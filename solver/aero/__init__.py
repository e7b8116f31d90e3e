"""Aerodynamic models behind one interface (:mod:`solver.aero.base`).

Every module of this package that defines ``MODEL`` (an :class:`~solver.aero.base.AeroModel`)
is a model, chosen in a wing file by ``[aero] model = MODEL.name``. Adding a model is adding
one such module: nothing else names it.
"""
from __future__ import annotations

import importlib
import pkgutil
from functools import cache

from solver import rules
from solver.aero.base import AeroModel, AeroOperator, GeneralizedForces

__all__ = ["AeroModel", "AeroOperator", "GeneralizedForces", "aero_model", "model_modules",
           "model_names"]


def model_modules() -> tuple[str, ...]:
    """The names of this package's modules (the models among them), unimported: what a
    worker process imports before its first task, so that the task does not."""
    return tuple(f"{__name__}.{info.name}" for info in pkgutil.iter_modules(__path__))


@cache
def _models() -> dict[str, AeroModel]:
    found: dict[str, AeroModel] = {}
    for name in model_modules():
        module = importlib.import_module(name)
        model = getattr(module, "MODEL", None)
        if model is not None:
            found[model.name] = model
    return dict(sorted(found.items(), key=lambda kv: (kv[0] != "strip", kv[0])))


def model_names() -> tuple[str, ...]:
    """The ``[aero] model`` values there are (strip theory first)."""
    return tuple(_models())


def aero_model(name: str) -> AeroModel:
    """The model called ``name``; :class:`~solver.rules.ModelError` at ``aero.model`` if none."""
    return _models()[rules.choice(name, "aero.model", model_names())]
