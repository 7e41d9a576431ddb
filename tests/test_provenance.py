"""rzdg.utils.provenance.git_commit: a benchmark's results or the docs written after a commit
leave it clean; a code change makes it dirty."""
import subprocess

from rzdg.utils.provenance import git_commit


def _git(repo, *args):
    subprocess.run(['git', *args], cwd=repo, check=True, capture_output=True)


def test_results_and_docs_do_not_make_a_commit_dirty(tmp_path):
    (tmp_path / 'benchmarks' / 'results').mkdir(parents=True)
    for name in ('code.py', 'README.md', 'benchmarks/results/run.json'):
        (tmp_path / name).write_text('0\n')
    _git(tmp_path, 'init', '-q')
    _git(tmp_path, 'add', '.')
    _git(tmp_path, '-c', 'user.name=t', '-c', 'user.email=t@t', 'commit', '-q', '-m', 'x')
    head = git_commit(tmp_path)
    assert len(head) == 40 and not head.endswith('-dirty')
    (tmp_path / 'benchmarks' / 'results' / 'run.json').write_text('1\n')
    (tmp_path / 'README.md').write_text('1\n')
    assert git_commit(tmp_path) == head
    (tmp_path / 'code.py').write_text('1\n')
    assert git_commit(tmp_path) == head + '-dirty'
