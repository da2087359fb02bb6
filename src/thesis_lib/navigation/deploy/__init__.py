"""Deployment mirror of thesis 001 (Cordella 2018, Ch. 1 and sec. 5.3.2; spec sec. 8.2-8.3).

The thesis ran its DDPG actor on the robot with TensorRT through ROS. Neither is available to the
book, so this package stands in for both in pure Python, one module a piece:

- :mod:`~thesis_lib.navigation.deploy.onnx`: ONNX export of the actor, onnxruntime inference, the
  torch/ONNX parity check, the TensorRT-FP16 emulation (weights rounded to float16) and the latency
  benchmark (claim C12, figure R12);
- :mod:`~thesis_lib.navigation.deploy.messages`: ROS-like messages and the scan-to-observation
  conversion;
- :mod:`~thesis_lib.navigation.deploy.geo`: GPS <-> local ENU;
- :mod:`~thesis_lib.navigation.deploy.bus`: an in-process publish/subscribe bus on a simulated clock;
- :mod:`~thesis_lib.navigation.deploy.node`: the policy node with its watchdog and timeline (R11);
- :mod:`~thesis_lib.navigation.deploy.bridge`: the 2-D simulator's sensors as messages, closing the loop.
"""
