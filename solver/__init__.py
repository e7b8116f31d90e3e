"""solver: section stiffness, modes, divergence and flutter of composite wings.

Pure numpy/scipy (and the aerodynamic libraries behind :mod:`solver.aero`). SI units and
radians inside. Read a wing with :func:`load_wing` (or build a :class:`Wing` in Python; it
checks itself), then :func:`analyze` it, or run its stages (:class:`Stages`) or a study
(:func:`run_study`).
"""
from solver.aero import model_names
from solver.analysis import (
                             Analysis,
                             Flutter,
                             MatchedPoint,
                             MeshExtrapolation,
                             Stages,
                             Structure,
                             analyze,
                             build_aero,
                             build_structure,
                             build_structures,
                             match_mach,
                             mesh_extrapolation,
                             solve_divergence,
                             solve_flutter,
                             solve_margins,
                             solve_modes,
)
from solver.io.results import analysis_json, matched_json, study_json
from solver.io.toml_reader import WingFileError
from solver.io.wingfile import load_wing, parse_wing
from solver.model import (
                             AeroOptions,
                             AnalysisOptions,
                             BeamSection,
                             BoxSection,
                             BoxStation,
                             Damage,
                             Flow,
                             Material,
                             PlateSection,
                             Ply,
                             Segment,
                             Stringer,
                             Web,
                             Wing,
)
from solver.notes import Note
from solver.rules import ModelError
from solver.stability.divergence import Divergence
from solver.stability.flutter import Crossing, Curves, FlutterSolution
from solver.stability.margins import Margin
from solver.structure.assembly import Model, assemble, assemble_many
from solver.structure.fields import Fields, fields
from solver.structure.modes import Modes, NoStiffnessError, natural_modes
from solver.structure.section import SectionProperties, section_properties
from solver.structure.static import StaticResult, load_vector, solve_static
from solver.studies.executor import LocalProcesses, Serial
from solver.studies.study import (
                             AirDensity,
                             DamageLevel,
                             DamageSite,
                             PlyRotation,
                             StudyPoint,
                             StudyResult,
                             SweepAngle,
                             run_study,
)
from solver.studies.variations import rotate_plies, with_damage, with_density, with_sweep
from solver.threads import limit_blas_threads

__all__ = [
    # files and the model
    "load_wing", "parse_wing", "WingFileError", "ModelError", "Wing", "Segment", "Material",
    "Ply", "BeamSection", "PlateSection", "BoxSection", "BoxStation", "Web", "Stringer",
    "Damage", "Flow", "AeroOptions", "AnalysisOptions", "model_names",
    # analysis and its stages
    "analyze", "Analysis", "Flutter", "Note", "Stages", "Structure", "build_structure",
    "build_structures", "solve_modes", "build_aero", "solve_divergence", "solve_flutter", "solve_margins",
    "Divergence", "FlutterSolution", "Crossing", "Curves", "Margin", "Modes", "NoStiffnessError",
    "analysis_json", "match_mach", "MatchedPoint", "matched_json", "mesh_extrapolation",
    "MeshExtrapolation",
    # structure
    "Model", "assemble", "assemble_many", "natural_modes", "SectionProperties",
    "section_properties", "Fields", "fields", "StaticResult", "load_vector", "solve_static",
    # studies
    "run_study", "PlyRotation", "DamageLevel", "DamageSite", "SweepAngle", "AirDensity",
    "StudyPoint", "StudyResult", "study_json", "Serial", "LocalProcesses", "rotate_plies",
    "with_damage", "with_sweep", "with_density", "limit_blas_threads",
]
