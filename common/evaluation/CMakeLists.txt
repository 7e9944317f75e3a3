# Model state against the simulator's ground truth: the figures of docs/accuracy.md, shared by the
# evaluation harness and the integration tests, and the pick-up judge (docs/pickup.md). The one
# library that knows both models and sim.
papertrack_library(evaluation
  SOURCES src/model_error.cpp src/pickup_judge.cpp src/true_paper_state.cpp
  DEPS papertrack::models papertrack::sim papertrack::markers papertrack::robot)
