import pathlib

from regmpc.common.cpu import cpuinfo_field

CPUINFO = """processor\t: 0
model name\t: Example CPU @ 2.0GHz
flags\t\t: fpu sse2 avx2 amx_bf16

processor\t: 1
model name\t: Another CPU
"""


def test_a_field_is_read_from_the_first_processor(tmp_path: pathlib.Path) -> None:
    (tmp_path / "cpuinfo").write_text(CPUINFO)
    assert cpuinfo_field("model name", tmp_path / "cpuinfo") == "Example CPU @ 2.0GHz"
    assert cpuinfo_field("flags", tmp_path / "cpuinfo") == "fpu sse2 avx2 amx_bf16"


def test_a_missing_field_or_file_gives_none(tmp_path: pathlib.Path) -> None:
    (tmp_path / "cpuinfo").write_text(CPUINFO)
    assert cpuinfo_field("microcode", tmp_path / "cpuinfo") is None
    assert cpuinfo_field("flags", tmp_path / "absent") is None
