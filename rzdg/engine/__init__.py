"""Hooks shared by the detectors and segmenters (mmengine registry)."""
from rzdg.engine.inference_time_hook import InferenceTimeHook

__all__ = ['InferenceTimeHook']
