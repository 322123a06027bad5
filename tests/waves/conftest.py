"""Waves tests: plan FFTs with FFTW_ESTIMATE and keep no wisdom file (fast, no side effects)."""
from nanoptera import config

config.set(fftw_planner="FFTW_ESTIMATE", wisdom_path="")
