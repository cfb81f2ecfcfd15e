"""Grey-box identification of a vehicle's design model from its recorded runs.

The functional core of ``auv identify`` (numpy/scipy, no ROS): :mod:`.data` holds the time
series at the control period, :mod:`.servo` the fin servo and its time constant,
:mod:`.structure` which coefficients each plane identifies and which it holds,
:mod:`.predictor` the model's Kalman one-step predictor, :mod:`.fit` the prediction-error
fit and its confidence intervals, :mod:`.excitation` the check that the data excites the
model, :mod:`.blackbox` the N4SID cross-check and :mod:`.report` the params.yaml and the
text the command prints. docs/identification.md says what is identified and how.
"""
