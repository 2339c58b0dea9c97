"""Evaluation protocols of the paper: H3.6M and CMU motion prediction, NTU recognition."""
