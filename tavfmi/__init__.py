"""tavfmi: the FMI layer TAV.fmu and Propulsion.fmu share, bundled into both.

Both Python FMUs are built on these modules, so that both meet one standard of robustness
(every get and set checked, refusals logged as errors instead of raised, serialized states
decoded without an exception):

- ``table``: the variable table's row type and the helpers that read it
- ``states``: the FMI states of an instance and the calls each allows, in one table (as the
  Reference-FMUs' masks), read by the FMI 2.0 and FMI 3.0 bindings
- ``snapshot``: FMU states as JSON-friendly values, their decoding and a restore that refuses
- ``metadata``: author, licence and version of the FMUs
- ``xml_additions``: what pythonfmu and pythonfmu3 leave out of a modelDescription.xml (units,
  ranges, InitialUnknowns, dependencies), added from the table
- ``fmi2``: the pythonfmu (FMI 2.0) base class: variables from a table onto a composed model
  object, checked get/set, the XML pythonfmu does not write, logging, FMU state

The package's name is unique on purpose: every Python FMU in one process shares one
interpreter and its module cache (pythonfmu: https://github.com/NTNU-IHB/PythonFMU/issues/36,
https://github.com/NTNU-IHB/PythonFMU/issues/228; pythonfmu3 too, no issue found), so a
generic name could meet another FMU's module. TAV.fmu and Propulsion.fmu bundle the same copy;
in one process the one imported first serves both, so couple FMUs built from one tavmodel
version.

Standard library only (``fmi2`` also needs the pythonfmu package that the FMU bundles).
"""
