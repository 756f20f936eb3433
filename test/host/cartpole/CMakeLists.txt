# heave_cartpole: the model's physics, the barycentric grid, the swing-up cost.
heave_add_test(NAME cartpole_test SOURCES cart_pole_test.cpp barycentric_test.cpp swing_up_test.cpp
               LIBS heave_cartpole LABELS unit)
