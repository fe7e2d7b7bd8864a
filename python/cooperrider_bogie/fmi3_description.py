"""The FMI 3.0 model description of an FMU, generated from its FMI 2.0 one
(fmus/<FMU>/modelDescription.xml, the one source of both): the same variables with the
same value references, names, units, start values and dependencies, written as FMI 3.0
writes them.

What changes, and why:
- GUID → instantiationToken; the same string, which the binary checks.
- Real → Float64, Integer → Int32; a String's start value becomes a <Start> element.
- The CoSimulation capabilities: FMI 3.0 has no input derivatives (its inputs hold over
  a step, as FMI 2.0's without fmi2SetRealInputDerivatives); the bogie may return early
  from fmi3DoStep when a wheel leaves the table (mightReturnEarlyFromDoStep).
- ModelStructure: FMI 3.0 names the unknowns and their dependencies by value reference,
  where FMI 2.0 gives indices into ModelVariables.
- Texts that name an FMI 2.0 function name its FMI 3.0 counterpart (NAMES); a text that
  names an FMI 2.0 function with none is an error, so the two descriptions cannot drift.

Uses the standard library alone (build_fmu runs before the venv exists).
"""

import re
import xml.etree.ElementTree as ET

# The FMI 2.0 names that descriptions use, and what FMI 3.0 calls them.
NAMES = {
    "fmi2SetupExperiment": "fmi3EnterInitializationMode",
    "fmi2EnterInitializationMode": "fmi3EnterInitializationMode",
    "fmi2ExitInitializationMode": "fmi3ExitInitializationMode",
    "fmi2SetDebugLogging": "fmi3SetDebugLogging",
    "fmi2DoStep": "fmi3DoStep",
    "fmi2Warning": "fmi3Warning",
    "fmi2Discard": "fmi3Discard",
    "fmi2Error": "fmi3Error",
}

TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
# The attributes of a variable and of its type element that FMI 3.0 keeps, in its order.
VARIABLE_ATTRIBUTES = ["name", "valueReference", "description", "causality", "variability",
                       "initial"]
TYPE_ATTRIBUTES = ["declaredType", "quantity", "unit", "displayUnit", "relativeQuantity",
                   "min", "max", "nominal", "unbounded", "start"]


class ConversionError(Exception):
    pass


def fmi3_text(text: str, where: str) -> str:
    """`text` with its FMI 2.0 function names made FMI 3.0's."""
    out = re.sub(r"fmi2\w+", lambda m: NAMES.get(m.group(0), m.group(0)), text)
    left = re.findall(r"fmi2\w+", out)
    if left:
        raise ConversionError(f"{where}: names {', '.join(sorted(set(left)))}, which FMI 3.0 "
                              f"does not have; add its counterpart to fmi3_description.NAMES "
                              f"or reword the text")
    return out


def convert(description_xml: bytes, might_return_early: bool) -> bytes:
    """The FMI 3.0 model description of the FMI 2.0 one `description_xml`."""
    old = ET.fromstring(description_xml)
    if old.get("fmiVersion") != "2.0":
        raise ConversionError(f"fmiVersion {old.get('fmiVersion')!r} is not 2.0")
    root = ET.Element("fmiModelDescription")
    root.set("fmiVersion", "3.0")
    for attribute in ["modelName", "description", "version"]:
        if old.get(attribute) is not None:
            root.set(attribute, fmi3_text(old.get(attribute), attribute))
    root.set("instantiationToken", old.get("guid"))
    root.set("generationTool", "cooperrider-bogie (generated from the FMI 2.0 modelDescription.xml)")
    root.set("variableNamingConvention", old.get("variableNamingConvention", "flat"))

    cs_old = old.find("CoSimulation")
    cs = ET.SubElement(root, "CoSimulation")
    cs.set("modelIdentifier", cs_old.get("modelIdentifier"))
    cs.set("canGetAndSetFMUState", cs_old.get("canGetAndSetFMUstate", "false"))
    cs.set("canSerializeFMUState", cs_old.get("canSerializeFMUstate", "false"))
    cs.set("providesDirectionalDerivatives", "false")
    cs.set("providesAdjointDerivatives", "false")
    cs.set("canHandleVariableCommunicationStepSize",
           cs_old.get("canHandleVariableCommunicationStepSize", "false"))
    cs.set("maxOutputDerivativeOrder", "0")
    cs.set("providesIntermediateUpdate", "false")
    cs.set("mightReturnEarlyFromDoStep", "true" if might_return_early else "false")
    cs.set("canReturnEarlyAfterIntermediateUpdate", "false")
    cs.set("hasEventMode", "false")

    for section in ["UnitDefinitions"]:
        element = old.find(section)
        if element is not None:
            root.append(element)
    categories = old.find("LogCategories")
    if categories is not None:
        for category in categories:
            category.set("description", fmi3_text(category.get("description", ""),
                                                  f"log category {category.get('name')}"))
        root.append(categories)
    experiment = old.find("DefaultExperiment")
    if experiment is not None:
        root.append(experiment)

    variables = ET.SubElement(root, "ModelVariables")
    value_references = []
    for var in old.find("ModelVariables").findall("ScalarVariable"):
        kind = next(iter(var))
        if kind.tag not in TYPES:
            raise ConversionError(f"variable {var.get('name')}: type {kind.tag} is not converted")
        new = ET.SubElement(variables, TYPES[kind.tag])
        for attribute in VARIABLE_ATTRIBUTES:
            value = var.get(attribute)
            if value is not None:
                if attribute == "description":
                    value = fmi3_text(value, f"variable {var.get('name')}")
                new.set(attribute, value)
        for attribute in TYPE_ATTRIBUTES:
            value = kind.get(attribute)
            if value is None:
                continue
            if kind.tag == "String" and attribute == "start":
                ET.SubElement(new, "Start").set("value", value)
            else:
                new.set(attribute, value)
        value_references.append(var.get("valueReference"))

    def references(indices: str) -> str:
        return " ".join(value_references[int(i) - 1] for i in indices.split())

    structure = ET.SubElement(root, "ModelStructure")
    old_structure = old.find("ModelStructure")
    for group, element in [("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")]:
        for unknown in old_structure.findall(f"{group}/Unknown"):
            new = ET.SubElement(structure, element)
            new.set("valueReference", references(unknown.get("index")))
            if unknown.get("dependencies") is not None:
                new.set("dependencies", references(unknown.get("dependencies")))
            if unknown.get("dependenciesKind") is not None:
                new.set("dependenciesKind", unknown.get("dependenciesKind"))
    if old_structure.find("Derivatives") is not None:
        raise ConversionError("ModelStructure/Derivatives: a Co-Simulation FMU declares none")

    ET.indent(root, space="  ")
    return (b'<?xml version="1.0" encoding="UTF-8"?>\n'
            + ET.tostring(root, encoding="utf-8", xml_declaration=False) + b"\n")
