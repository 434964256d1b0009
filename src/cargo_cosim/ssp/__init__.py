"""SSP 1.0 files as data: read, validate, resolve, write and pack .ssp/.ssd/.ssv/.ssm/.ssb.

Public API::

    load_system(path, *, variant=None, parameter_set=None, overrides=()) -> FlatSystem
    read_ssd(path) -> SystemStructure;  read_ssv(path) -> ParameterSet;  read_ssm(path) -> ParameterMapping
    read_ssb(path) -> SignalDictionary
    write_ssd(ssd, path);  write_ssv(parameter_set, path);  write_ssb(dictionary, path)
    ssd_to_xml(ssd) / ssv_to_xml(pset) / ssb_to_xml(dictionary) -> bytes
    pack_system(ssp_source_dir, fmu_paths, out) -> Path
    unpack_ssp(path, limits=ArchiveLimits()) -> Path

``path`` is an .ssp archive (unpacked safely into a cache keyed by its SHA-256, :mod:`.archive`), a folder with
``SystemStructure.ssd`` or a bare .ssd file. ``variant`` names a variant .ssd beside SystemStructure.ssd (file
stem). ``parameter_set`` is NAME (``resources/NAME.ssv``) or a path to an .ssv; its names are hierarchical
(``road.amplitude``) and it is applied after all of the SSD's bindings. ``overrides`` are
``component.variable=value`` strings, typed by the FMU variable, applied last. Precedence in detail:
:mod:`.bindings`. Connection checks and flattening (nested systems, units, transformations): :mod:`.connect`;
signal dictionaries (SignalDictionaryReference, .ssb) become ordinary connections: :mod:`.signal_dictionary`.
Structural parameters (SSP 2.0 / FMI 3.0) are applied first, so arrays they size have that size in every check:
:mod:`.structural`.
Errors: :class:`~cargo_cosim.errors.SspError` and subclasses (archive, schema, connection) and
:class:`~cargo_cosim.errors.OptionError` for overrides; all connection problems come in one
:class:`~cargo_cosim.errors.SspConnectionError` (``.problems`` holds them one by one).

Step size: ``DefaultExperiment`` carries two equivalent annotations, ours and libcosim's (ecos reads the same)::

    <ssd:DefaultExperiment startTime="0.0" stopTime="60.0">
      <ssd:Annotations>
        <ssc:Annotation type="com.opensimulationplatform">
          <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.001"/></osp:Algorithm>
        </ssc:Annotation>
        <ssc:Annotation type="org.cargo-cosim.fixed-step">
          <cc:FixedStep stepSize="0.001"/>
        </ssc:Annotation>
      </ssd:Annotations>
    </ssd:DefaultExperiment>

with ``xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations"`` and
``xmlns:cc="urn:cargo-cosim:ssp-annotations:1"``. Either alone is enough; if both are present they must agree.

Why our own reader and not pyssp-standard (0.9.1, evaluated): its objects are mutable and are where edits happen
(runtime state on parsed objects is what STYLE.md forbids); its Connection reader drops transformations and
``suppressUnitConversion``; it unpacks archives with ``zipfile.extractall`` into a temporary folder that is deleted
on exit (no content-hash cache, no size/ratio/file-count limits); it parses with lxml's default parser (entity
resolution on) and validates with ``xmlschema`` on request only; it does not flatten nested systems, resolve
units, apply binding precedence or check connections against model descriptions, which is most of the work here.
What we would reuse (element classes) is the small part, so we parse with lxml directly against the XSDs FMPy
ships and keep the data in frozen dataclasses (:mod:`.model`).
"""

from __future__ import annotations

from .archive import ArchiveLimits, unpack_ssp
from .flat import (
    DefaultExperiment,
    FlatComponent,
    FlatConnection,
    FlatSystem,
    ScalarValue,
    VariableRef,
    VariableType,
)
from .loader import load_system
from .reader import read_ssb, read_ssd, read_ssm, read_ssv
from .writer import pack_system, ssb_to_xml, ssd_to_xml, ssv_to_xml, write_ssb, write_ssd, write_ssv

__all__ = [
    "load_system",
    "read_ssd",
    "read_ssv",
    "read_ssm",
    "read_ssb",
    "write_ssd",
    "write_ssv",
    "write_ssb",
    "ssd_to_xml",
    "ssv_to_xml",
    "ssb_to_xml",
    "pack_system",
    "unpack_ssp",
    "ArchiveLimits",
    "FlatSystem",
    "FlatComponent",
    "FlatConnection",
    "DefaultExperiment",
    "VariableRef",
    "VariableType",
    "ScalarValue",
]
