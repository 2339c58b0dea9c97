"""The names of the inference precisions, without importing torch or ONNX Runtime.

The parameter schema (:mod:`ngc_ros.pipeline.parameters`) and the ``replay`` tool's
choices check a precision by name before any model is loaded; live playback in
particular must not import torch. :mod:`ngc_ros.model.precision` makes them.
"""

PRECISIONS = ('float32', 'int8')
#: Precisions that are asked for but not offered, and why.
REFUSED = {
    'bfloat16': "ONNX's LSTM operator has no bfloat16 type and ONNX Runtime's CPU provider "
                'no bfloat16 matrix product, so no bfloat16 graph of the network runs there',
}
