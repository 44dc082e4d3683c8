"""
Tests of the documentation: every reference resolves, and the docs speak to their readers.

The README, BENCHMARKS.md, docs/, config/params.yaml and the module docstrings are checked
as text (no DDS); the monitor's parameters are read from the node itself, in-process on a
private rclpy Context.
"""

import hashlib
import io
from pathlib import Path
import re
import subprocess
from typing import Any, Iterator, List, Tuple

import pytest
from rot_convert.node.params import ALL_INPUT_TYPES

ROOT = Path(__file__).resolve().parents[1]

#: The Apache License 2.0 as the Apache Software Foundation publishes it.
APACHE_2_SHA256 = 'cfc7749b96f63bd31c3c42b5c471bf756814053e847c10f3eb003417bc523d30'

#: Paths that exist only after a build, a run or in an installation.
GENERATED = ('install/', 'build/', 'log/', 'bench/results/', '/tmp/', '.venv/')

#: Parameters every rclpy node has.
RCLPY_PARAMETERS = ('use_sim_time', 'start_type_description_service')

DOCS = ['README.md', 'BENCHMARKS.md', *(f'docs/{p.name}' for p in (ROOT / 'docs').glob('*.md'))]


def tracked_files() -> List[str]:
    """Return the repository's files (git ls-files), or every file when git is missing."""
    try:
        result = subprocess.run(['git', 'ls-files'], cwd=ROOT, capture_output=True, text=True,
                                timeout=30)
    except OSError:
        result = None
    if result is None or result.returncode != 0 or not result.stdout:
        return [str(p.relative_to(ROOT)) for p in ROOT.rglob('*') if p.is_file()]
    files = result.stdout.split()
    # Files of this change that are not committed yet count too.
    return files + [str(p.relative_to(ROOT)) for p in (ROOT / 'test').rglob('*.py')]


def references(path: str) -> Iterator[Tuple[str, str]]:
    """Yield (reference, path) for each file a document or module names."""
    text = (ROOT / path).read_text()
    for match in re.finditer(r'`{1,2}([\w./<>*-]+\.(?:py|md|yaml|txt|xml|json|cfg))`{1,2}',
                             text):
        yield match.group(1), path
    for match in re.finditer(r'\]\(([^)#\s]+)\)', text):
        if not re.match(r'[a-z]+://', match.group(1)):
            yield match.group(1), path


def resolves(reference: str, doc: str, files: List[str]) -> bool:
    """Tell whether ``reference``, named in ``doc``, is a file of the repository."""
    if '<' in reference or '*' in reference or reference.startswith(GENERATED):
        return True
    candidates = [reference, str(Path(doc).parent / reference), f'rot_convert/{reference}']
    if any((ROOT / c).exists() for c in candidates):
        return True
    # A bare file name (``bench_node.py``) names the one file of that name.
    return '/' not in reference and any(f.rsplit('/', 1)[-1] == reference for f in files)


def test_every_file_reference_resolves() -> None:
    files = tracked_files()
    sources = DOCS + ['config/params.yaml'] + [
        f for f in files if f.endswith('.py') and f.startswith(('rot_convert/', 'bench/'))]
    missing = [(ref, doc) for source in sorted(set(sources)) for ref, doc in references(source)
               if not resolves(ref, doc, files)]
    assert not missing, missing


@pytest.mark.parametrize('doc', DOCS + ['config/params.yaml', 'package.xml'])
def test_docs_speak_to_users_and_maintainers(doc: str) -> None:
    text = (ROOT / doc).read_text()
    for pattern in (r'\bthe issue\b', r"\bissue's\b", r'\(owner:', r'notes/',
                    r'/tmp/[\w.-]*venv', r'/home/\w', r'probe-venv'):
        assert not re.search(pattern, text, re.IGNORECASE), (doc, pattern)


def test_license_is_the_apache_2_text() -> None:
    license_text = (ROOT / 'LICENSE').read_bytes()
    assert hashlib.sha256(license_text).hexdigest() == APACHE_2_SHA256
    assert '<license>Apache-2.0</license>' in (ROOT / 'package.xml').read_text()
    assert "license='Apache-2.0'" in (ROOT / 'setup.py').read_text()
    assert '[LICENSE](LICENSE)' in (ROOT / 'README.md').read_text()


def test_params_yaml_names_every_input_type() -> None:
    lines = (ROOT / 'config' / 'params.yaml').read_text().splitlines()
    index = next(k for k, line in enumerate(lines) if line.strip().startswith('input_type:'))
    comment = ''
    for line in reversed(lines[:index]):
        if not line.strip().startswith('#'):
            break
        comment = line + comment
    named = set(re.findall(r'\w+', comment))
    assert set(ALL_INPUT_TYPES) <= named, set(ALL_INPUT_TYPES) - named


def test_the_node_page_says_where_colcon_comes_from() -> None:
    page = (ROOT / 'docs' / 'node.md').read_text()
    paragraph = next(p for p in page.split('\n\n') if 'catkin_pkg' in p)
    requirements = {
        name: (ROOT / name).read_text().lower()
        for name in ('requirements.txt', 'requirements-dev.txt')}
    for package in ('colcon-common-extensions', 'colcon-ros', 'catkin_pkg'):
        assert package in paragraph
        homes = [name for name, text in requirements.items()
                 if re.search(rf'^{re.escape(package.lower())}\b', text, re.MULTILINE)]
        assert homes == ['requirements-dev.txt'], (package, homes)
    assert 'requirements-dev.txt' in paragraph


def test_the_monitor_page_documents_every_monitor_parameter(ros_context: Any) -> None:
    from rot_convert.demo.monitor import Monitor

    node = Monitor(out=io.StringIO(), context=ros_context)
    try:
        parameters = {name: p.value for name, p in node.get_parameters_by_prefix('').items()
                      if name not in RCLPY_PARAMETERS}
    finally:
        node.destroy_node()
    page = (ROOT / 'docs' / 'monitor.md').read_text()
    assert set(parameters) == {'converter', 'input', 'lines_per_second', 'time_origin'}
    for name, value in parameters.items():
        row = re.search(rf'^\| `{name}` \| `?([^|`]+)`? \|', page, re.MULTILINE)
        assert row, f'monitor parameter {name} is not in docs/monitor.md'
        shown = str(value) if value != '' else "''"
        assert row.group(1).strip() == shown, (name, row.group(1), value)


def table_rows(text: str, heading: str) -> List[Tuple[str, ...]]:
    """Return the rows of the first Markdown table after ``heading``, as tuples of cells."""
    section = text[text.index(heading):]
    rows: List[Tuple[str, ...]] = []
    for line in section.splitlines()[1:]:
        if line.startswith('|'):
            rows.append(tuple(cell.strip() for cell in line.strip('|').split('|')))
        elif rows:
            break
    return rows[2:]      # past the header and the alignment row


def test_performance_figures_are_benchmarks_figures_of_today() -> None:
    readme = table_rows((ROOT / 'docs' / 'performance.md').read_text(),
                        '## The figures in short')
    today = {row[0]: row[1] for row in
             table_rows((ROOT / 'BENCHMARKS.md').read_text(), "## Today's figures")}
    assert readme and today
    for figure, value in readme:
        assert figure in today, f'figure {figure!r} is not in BENCHMARKS.md'
        assert today[figure] == value, (figure, value, today[figure])


def test_benchmarks_opens_with_todays_figures() -> None:
    text = (ROOT / 'BENCHMARKS.md').read_text()
    headings = re.findall(r'^## (.+)$', text, re.MULTILINE)
    assert headings[0] == "Today's figures", headings
    rows = table_rows(text, "## Today's figures")
    assert all(len(row) == 4 and row[2] and row[3] for row in rows), rows


# --- the README as the user's path -----------------------------------------------------------

#: The README's sections, in the order a new user needs them.
README_SECTIONS = ['Two commands', 'The converter on your topic', 'Inputs, outputs, parameters',
                   'Frames, several inputs, the command, bags, tf_transformations',
                   'From tf_transformations', 'Limits and security', 'Documentation',
                   'License']

#: The topics of one paragraph each, in order: (its bold lead or heading, the page it links).
README_TOPICS = [('**Frames.**', 'docs/frames.md'), ('**Several inputs.**', 'docs/multi-input.md'),
                 ('**The command.**', 'docs/command.md'), ('**Bags.**', 'docs/bags.md'),
                 ('## From tf_transformations', 'docs/transformations.md')]


def test_readme_is_short_and_the_converter_comes_early() -> None:
    data = (ROOT / 'README.md').read_bytes()
    assert len(data) <= 15 * 1024, len(data)
    first_run = data.find(b'\nros2 run rot_convert converter ')
    assert 0 <= first_run < 4 * 1024, first_run


def test_readme_sections_come_in_the_users_order() -> None:
    text = (ROOT / 'README.md').read_text()
    assert re.findall(r'^## (.+)$', text, re.MULTILINE) == README_SECTIONS
    intro = text[text.index('\n') + 1:text.index('\n## ')].strip().splitlines()
    assert 0 < len(intro) <= 5, intro
    # Two commands, then where ros2 comes from, near the top.
    assert text.index('make run') < text.index('Where `ros2` comes from') < 4 * 1024


@pytest.mark.parametrize('lead,page', README_TOPICS)
def test_each_readme_topic_is_one_paragraph_one_example_and_a_link(lead: str,
                                                                   page: str) -> None:
    text = (ROOT / 'README.md').read_text()
    start = text.index(lead) + (len(lead) + 1 if lead.startswith('#') else 0)
    ends = [text.find(mark, start + 1) for mark in ('\n**', '\n## ')]
    part = text[start:min(e for e in ends if e >= 0)]
    prose = [p for p in re.split(r'```.*?```', part, flags=re.S) if p.strip()]
    assert len(prose[0].strip().split('\n\n')) == 1, prose[0]
    assert f']({page})' in prose[0], (lead, page)
    assert len(re.findall(r'```(?:bash|python)\n', part)) == 1, part
