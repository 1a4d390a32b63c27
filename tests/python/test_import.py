import hmmotion


def test_import_without_anything_else_first():
    # the RPATH lets _core find libpinocchio/boost in cmeel.prefix without importing them first
    assert hmmotion.__version__ == "0.1.0"
    assert issubclass(hmmotion.InvalidArgumentError, ValueError)
    assert issubclass(hmmotion.ModelFileError, ValueError)
    assert issubclass(hmmotion.NumericalError, ArithmeticError)
