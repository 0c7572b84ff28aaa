"""Checks a keystore that launch_scripts/keystore.sh made, with independent tools:
every governance and permissions document validates against the OMG DDS Security 1.1
schemas (tests/security_schemas/, by the xmlschema package), and each signed .p7s carries
(as read by Python's own MIME parser) exactly the XML document beside it.

    python check_keystore.py KEYSTORE   prints {"documents": N, "grants": {enclave: {...}}}
"""
import email
import json
import pathlib
import sys

import xmlschema

HERE = pathlib.Path(__file__).resolve().parent
SCHEMAS = HERE.parent / "security_schemas"


def signed_text(p7s: pathlib.Path) -> str:
    """The signed part of an S/MIME multipart/signed document (its first part)."""
    msg = email.message_from_bytes(p7s.read_bytes())
    if msg.get_content_type() != "multipart/signed":
        raise SystemExit(f"{p7s}: not multipart/signed but {msg.get_content_type()}")
    signed = msg.get_payload()[0]
    return signed.get_payload(decode=True).decode()


def as_list(x):
    """xmlschema gives a repeated element as a list and a single one as itself."""
    return x if isinstance(x, list) else [x]


def main() -> None:
    ks = pathlib.Path(sys.argv[1])
    governance = xmlschema.XMLSchema(SCHEMAS / "omg_shared_ca_governance.xsd")
    permissions = xmlschema.XMLSchema(SCHEMAS / "omg_shared_ca_permissions.xsd")
    documents = 0
    grants = {}
    for xml in sorted((ks / "enclaves").rglob("*.xml")):
        schema = governance if xml.name == "governance.xml" else permissions
        schema.validate(str(xml))
        text = xml.read_text()
        inside = signed_text(xml.with_suffix(".p7s"))
        # S/MIME text mode signs the document with CRLF line ends.
        if inside.replace("\r\n", "\n") != text:
            raise SystemExit(f"{xml.with_suffix('.p7s')} does not carry {xml}")
        documents += 1
        if schema is permissions:
            doc = permissions.to_dict(str(xml))
            for grant in as_list(doc["permissions"]["grant"]):
                rule = as_list(grant["allow_rule"])[0]
                topics = lambda kind: sorted(
                    t for c in as_list(rule.get(kind, [])) for t in as_list(c["topics"]["topic"])
                )
                grants[str(xml.parent.relative_to(ks / "enclaves"))] = {
                    "subject": grant["subject_name"],
                    "publish": topics("publish"),
                    "subscribe": topics("subscribe"),
                    "default": grant["default"],
                }
    print(json.dumps({"documents": documents, "grants": grants}))


if __name__ == "__main__":
    main()
