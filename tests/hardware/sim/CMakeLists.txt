# Simulated plant and devices.
bws_add_test(test_sim
  SOURCES test_coupling.cpp test_plant.cpp test_sensors.cpp test_devices.cpp
  LIBS bws_sim bws_subject bws_core)

# Its own binary: it replaces the global operator new.
bws_add_test(test_sim_allocation
  SOURCES test_allocation.cpp
  LIBS bws_sim bws_core)
