import pickle

from onedemo.errors import InputError, ProgramError


def test_input_errors_cross_process_boundaries_with_their_fields() -> None:
    err = ProgramError("program.drl", 3, "expected a call, found an import")
    again = pickle.loads(pickle.dumps(err))
    assert isinstance(again, ProgramError) and isinstance(again, InputError)
    assert (again.file, again.line, again.message) == ("program.drl", 3, "expected a call, found an import")
    assert str(again) == str(err)
