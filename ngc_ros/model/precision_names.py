"""The names of the inference precisions, without importing torch.

The parameter schema (:mod:`ngc_ros.pipeline.parameters`) and the ``replay`` tool's
choices check a precision by name before any model is loaded; live playback in
particular must not import torch. :mod:`ngc_ros.model.precision` implements them.
"""

PRECISIONS = ('float32', 'bfloat16', 'int8')
