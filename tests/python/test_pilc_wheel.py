"""The installed wheel is the one users get: abi3 for CPython >= 3.9, manylinux2014 (its
extension module needs at most glibc 2.17, the symbol versions of its ELF version needs, what
`objdump -T` shows), with the FMU inside."""

import importlib.metadata
import pathlib
import re
import struct

from pilc_package import import_pilc

pilc = import_pilc()

GLIBC_MAX = (2, 17)
SHT_GNU_VERNEED = 0x6FFFFFFE


def needed_versions(elf: bytes) -> list:
    """The symbol version names (GLIBC_2.14, ...) a 64-bit little-endian ELF file needs."""
    assert elf[:4] == b"\x7fELF" and elf[4] == 2 and elf[5] == 1, "a 64-bit little-endian ELF"
    shoff, = struct.unpack_from("<Q", elf, 0x28)
    shentsize, shnum = struct.unpack_from("<HH", elf, 0x3A)
    sections = [
        struct.unpack_from("<IIQQQQIIQQ", elf, shoff + k * shentsize) for k in range(shnum)
    ]
    names = []
    for _, kind, _, _, offset, _, link, info, _, _ in sections:
        if kind != SHT_GNU_VERNEED:
            continue
        strtab = sections[link][4]

        def string(at):
            end = elf.index(b"\0", strtab + at)
            return elf[strtab + at:end].decode()

        need = offset
        for _ in range(info):  # Elf64_Verneed: version, cnt, file, aux, next
            _, count, _, aux, next_need = struct.unpack_from("<HHIII", elf, need)
            entry = need + aux
            for _ in range(count):  # Elf64_Vernaux: hash, flags, other, name, next
                _, _, _, name, next_aux = struct.unpack_from("<IHHII", elf, entry)
                names.append(string(name))
                entry += next_aux
            need += next_need
    return names


def glibc(names: list) -> list:
    return [tuple(int(p) for p in m.group(1, 2))
            for m in (re.fullmatch(r"GLIBC_(\d+)\.(\d+)(\.\d+)?", n) for n in names) if m]


def extension_module() -> pathlib.Path:
    found = list(pathlib.Path(pilc.__file__).parent.glob("_native*.so"))
    assert len(found) == 1, found
    return found[0]


def test_the_extension_module_needs_at_most_glibc_2_17():
    versions = glibc(needed_versions(extension_module().read_bytes()))
    assert versions, "no GLIBC_ version needed: not the ELF file expected"
    assert max(versions) <= GLIBC_MAX, (
        f"{extension_module()} needs GLIBC_{max(versions)[0]}.{max(versions)[1]}: build the "
        "wheel with zig (scripts/wheel.sh without WHEEL_NATIVE)")


def test_the_reader_sees_this_pythons_glibc_needs():
    import sys

    # The interpreter links glibc natively: it needs at least the x86_64 baseline GLIBC_2.2.5.
    versions = glibc(needed_versions(pathlib.Path(sys.executable).resolve().read_bytes()))
    assert (2, 2) in versions, versions


def test_the_wheel_is_abi3_manylinux2014():
    wheel = importlib.metadata.distribution("pilc").read_text("WHEEL") or ""
    tags = re.findall(r"^Tag: (.+)$", wheel, re.MULTILINE)
    assert "cp39-abi3-manylinux2014_x86_64" in tags, tags
    assert "cp39-abi3-manylinux_2_17_x86_64" in tags, tags


def test_the_wheel_carries_the_fmu():
    import zipfile

    with zipfile.ZipFile(pilc.fmu_path()) as fmu:
        assert "binaries/linux64/BallScrewStage.so" in fmu.namelist()
        assert "modelDescription.xml" in fmu.namelist()
