# heave_cartpole: the cart-pole swing-up of thesis Fig. 4-2 (`heave reproduce --figure 4-2`): the
# model, barycentric grid interpolation, the swing-up episode's cost. Eigen only.
add_library(heave_cartpole src/cart_pole.cpp src/barycentric.cpp src/swing_up.cpp)
target_include_directories(heave_cartpole PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(heave_cartpole PUBLIC Eigen3::Eigen PRIVATE heave_warnings)
