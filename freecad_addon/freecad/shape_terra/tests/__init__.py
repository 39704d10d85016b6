"""Headless tests of the add-on, run inside FreeCAD:

    freecadcmd -t freecad.shape_terra.tests.test_core    (plumbing, must pass)
    freecadcmd -t freecad.shape_terra.tests.test_truth   (against fixture truth)

scripts/freecad_tests.sh runs them with HOME pointed at a temporary folder.
"""
