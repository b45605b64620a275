maif_add_doctest(NAME test_arm_model SOURCES test_arm_description.cpp test_rigid_body_model.cpp
                 LIBS maif_plant LABELS "sanitize")
maif_add_doctest(NAME test_plant SOURCES test_plant_physics.cpp test_plant_behaviour.cpp test_torque_contract.cpp
                 LIBS maif_plant LABELS "sanitize")
