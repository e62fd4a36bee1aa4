# Offline tools. throwmap-genmodel writes assets/hubo_khr4 from the published facts.
add_subdirectory(hubo_model_gen)
