# heave_learning: the learner (weight perturbation, samplers, SNR, reshaping, gradient estimates)
# and the peer optimisers. heave_common (for heave::Error), Eigen, NLopt and Ceres only: no LCM, no
# TOML, no I/O.
add_library(heave_learning
  src/random.cpp
  src/sampler.cpp
  src/gaussian_sampler.cpp
  src/shell_sampler.cpp
  src/reshaped_gaussian.cpp
  src/reshaped_shell.cpp
  src/snr.cpp
  src/reshape.cpp
  src/momentum_estimate.cpp
  src/regression_estimate.cpp
  src/weight_perturbation.cpp
  src/weight_perturbation_state.cpp
  src/peers/optimizer.cpp
  src/peers/ars.cpp
  src/peers/pgpe.cpp
  src/peers/spsa.cpp
  src/peers/nlopt_peer.cpp
)
target_include_directories(heave_learning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_learning PUBLIC heave_common Eigen3::Eigen NLopt::nlopt Ceres::ceres PRIVATE heave_warnings)
