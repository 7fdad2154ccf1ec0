"""Perception: wrist RGB-D frames and text to 3-D object nodes of the SOSG (paper IV-A.2).

Agent side: sees only the Observation (RGB, depth, intrinsics, camera pose) and text.
:class:`~unimanip.perception.pipeline.Perception` runs a detector backend (``classic`` by
default; ``yoloe``, ``gdino-sam``; the evaluation-only ``oracle``) and folds what it
finds into the graph; :func:`~unimanip.perception.grounding.ground` resolves a referring
expression on it.
"""
