"""Rerun recordings of a run for reviewers: the only package that imports rerun."""

from facesim.viz.recording import RecordingOptions, view_recording, write_recording

__all__ = ["RecordingOptions", "view_recording", "write_recording"]
