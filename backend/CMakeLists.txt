# backend/: everything a live round needs. One library per concept folder;
# s2c_backend bundles them. Nothing here includes training/, hardware/, ui/ or app/.
add_subdirectory(base)
add_subdirectory(game)
add_subdirectory(nn)
add_subdirectory(sim)
add_subdirectory(filter)
add_subdirectory(policy)
add_subdirectory(comm)
add_subdirectory(trial)
add_subdirectory(console)

add_library(s2c_backend INTERFACE)
target_link_libraries(s2c_backend INTERFACE s2c_base s2c_game s2c_nn s2c_sim s2c_filter s2c_policy s2c_comm s2c_mcap s2c_trial s2c_console)
