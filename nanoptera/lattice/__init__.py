"""Lattice dynamics of the locally resonant granular chain (eq. 29, Sec. IV).

Public names: :class:`Chain`, :class:`InitialState`, :func:`simulate`,
:class:`SimulationResult`, :func:`rescale_impulse`, the integrators
(:class:`DOP853`, :class:`Verlet`, :class:`Yoshida4`, :class:`Yoshida6`), the observers
(:class:`PrimaryPeaks`, :class:`StrainSamples`, :class:`BeadVelocities`,
:class:`LastBeadMaxVelocity`, :class:`EnergyCheckpoints`, :class:`Snapshots`) and the
stop event :class:`LastBeadSettled`.  Post-processing lives in
:mod:`nanoptera.lattice.diagnostics`.
"""
from .chain import Chain
from .dop853 import DOP853
from .observers import (BeadVelocities, EnergyCheckpoints, LastBeadMaxVelocity, LastBeadSettled,
                        PrimaryPeaks, Snapshots, StrainSamples)
from .scaling import rescale_impulse
from .simulate import METHODS, SimulationResult, simulate
from .state import InitialState
from .symplectic import SymplecticIntegrator, Verlet, Yoshida4, Yoshida6

__all__ = ["Chain", "InitialState", "simulate", "SimulationResult", "rescale_impulse",
           "DOP853", "Verlet", "Yoshida4", "Yoshida6", "SymplecticIntegrator", "METHODS",
           "PrimaryPeaks", "StrainSamples", "BeadVelocities", "LastBeadMaxVelocity",
           "EnergyCheckpoints", "Snapshots", "LastBeadSettled"]
