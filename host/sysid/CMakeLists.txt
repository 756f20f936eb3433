# heave_sysid: system identification (docs/sysid.md): the plant's own equations fitted to a tank's
# logged 1 kHz samples with Ceres, and the excitation run that makes such a log (heave sysid,
# heave excite).
add_library(heave_sysid
  src/log_data.cpp
  src/model.cpp
  src/gust_filter.cpp
  src/polish.cpp
  src/fit.cpp
  src/segment_cost.cpp
  src/residual_stats.cpp
  src/fit_output.cpp
  src/reward_prediction.cpp
  src/bootstrap.cpp
  src/excite.cpp
)
target_include_directories(heave_sysid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_sysid PUBLIC heave_simrig heave_session heave_sim heave_common Ceres::ceres Eigen3::Eigen
                      PRIVATE NLopt::nlopt heave_warnings)
