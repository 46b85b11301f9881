#Mixing and dispersion maths(core analysis module) and the two observer
#plugins loaded through the registry.
sqdem_add_test(mixing_lacey SOURCES test_lacey.cpp)
    sqdem_add_test(mixing_dispersion SOURCES test_dispersion.cpp)
        sqdem_add_test(mixing_observers SOURCES test_mixing_observers.cpp)
#The plugins must exist before the tests dlopen them from the build tree.
            add_dependencies(test_mixing_lacey sqdem_observer_lacey)
                add_dependencies(test_mixing_dispersion sqdem_observer_dispersion)
                    add_dependencies(test_mixing_observers sqdem_observer_lacey sqdem_observer_dispersion)
