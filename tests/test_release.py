"""A citable release: one version (ehdob_core.__version__) everywhere, a valid CITATION.cff, a changelog.

CITATION.cff is checked against the rules of the Citation File Format 1.2.0
(its schema's top-level keys, required keys, the shapes of authors, dates and
references); the official JSON schema is not vendored.
"""
from __future__ import annotations

import datetime
import importlib.metadata
import re
import tomllib

import pytest
import yaml

import browser_support as bs
import ehdob_core

ROOT = bs.ROOT
VERSION = ehdob_core.__version__

#: Top-level keys of CFF 1.2.0 (the schema allows no others).
CFF_KEYS = {"abstract", "authors", "cff-version", "commit", "contact", "date-released", "doi", "identifiers",
            "keywords", "license", "license-url", "message", "preferred-citation", "references", "repository",
            "repository-artifact", "repository-code", "title", "type", "url", "version"}
PERSON_KEYS = {"address", "affiliation", "alias", "city", "country", "email", "family-names", "fax",
               "given-names", "name-particle", "name-suffix", "orcid", "post-code", "region", "tel", "website"}
ENTITY_KEYS = {"address", "alias", "city", "country", "date-end", "date-start", "email", "fax", "location",
               "name", "orcid", "post-code", "region", "tel", "website"}


@pytest.fixture(scope="module")
def cff():
    # dates stay strings: CFF dates are strings in YYYY-MM-DD form
    class Loader(yaml.SafeLoader):
        pass

    Loader.yaml_implicit_resolvers = {k: [r for r in v if r[0] != "tag:yaml.org,2002:timestamp"]
                                      for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
    return yaml.load((ROOT / "CITATION.cff").read_text(encoding="utf8"), Loader=Loader)


def _check_authors(authors, where):
    assert isinstance(authors, list) and authors, f"{where}: authors must be a non-empty list"
    for a in authors:
        keys = set(a)
        if "name" in keys:                    # an entity
            assert keys <= ENTITY_KEYS and isinstance(a["name"], str) and a["name"], (where, a)
        else:                                 # a person
            assert keys <= PERSON_KEYS and ("family-names" in keys or "given-names" in keys), (where, a)


def test_citation_cff_is_valid_cff_1_2_0(cff):
    assert cff["cff-version"] == "1.2.0"
    assert set(cff) <= CFF_KEYS, f"keys CFF 1.2.0 does not know: {set(cff) - CFF_KEYS}"
    for key in ("message", "title", "authors"):
        assert cff.get(key), f"CFF requires {key!r}"
    assert isinstance(cff["message"], str) and isinstance(cff["title"], str)
    _check_authors(cff["authors"], "CITATION.cff")
    assert cff.get("type", "software") in ("software", "dataset")
    datetime.date.fromisoformat(cff["date-released"])             # YYYY-MM-DD, a real date
    assert re.fullmatch(r"[A-Za-z0-9.+-]+", cff["license"]), "license: an SPDX identifier"
    assert all(isinstance(k, str) and k for k in cff.get("keywords", []))
    for ref in cff.get("references", []):
        assert ref.get("type") and ref.get("title"), ref
        _check_authors(ref.get("authors"), f"reference {ref.get('title')!r}")


def test_one_version_everywhere(cff):
    assert re.fullmatch(r"\d+\.\d+\.\d+", VERSION)
    assert str(cff["version"]) == VERSION, "CITATION.cff's version is not ehdob_core.__version__"
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf8"))
    assert "version" not in project["project"] and "version" in project["project"]["dynamic"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "ehdob_core.__version__"}
    assert importlib.metadata.version("ehdob_core") == VERSION, "reinstall: pip install -e ."
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf8")
    versions = re.findall(r"^## (\d+\.\d+\.\d+)\b", changelog, re.M)
    assert versions and versions[0] == VERSION, f"CHANGELOG.md's latest entry {versions[:1]} is not {VERSION}"
    assert "0.1.0" in versions
    latest = changelog.split(f"## {VERSION}", 1)[1].split("\n## ", 1)[0]
    assert "### Numbers that changed" in latest, "every version says which numbers changed"


def test_version_in_the_footer_of_every_page(book_html_dir):
    missing = [doc for doc in bs.toc_pages()
               if f'<span class="ehdob-version">ehdob {VERSION}</span>' not in
               (book_html_dir / f"{doc}.html").read_text(encoding="utf8")]
    assert not missing, f"pages without 'ehdob {VERSION}' in the footer: {missing}"
