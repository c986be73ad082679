# Copyright 2026 iscm_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
``iscm-replay --loop … &`` from a script, then ``kill -INT``: a clean stop (issue 18).

A background job of a non-interactive shell starts with SIGINT ignored; rclpy's own
handler then never ran, its context was shut down under the looping replay, and the next
publish raised "publisher's context is invalid" (exit 1, 10 of 10 tries).  This runs the
report's steps literally, in a bash script, and checks first that the job really
inherited SIGINT as ignored (else the test would not test the case).
"""

import os
import shutil
import subprocess
import sys

from iscm_ros.entry_points import EXECUTABLES
from iscm_ros.tools.ros_env import isolated_environment, random_domain_id
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RECORDING = os.path.join(REPO, 'config', 'macpherson_damper_bump.csv')
JOBS = 2
#: The module the installed iscm-replay runs.
REPLAY_MODULE = 'iscm_ros.tools.replay'

SCRIPT = r"""
set -u
"$PY" -c 'import signal as s; print("SIGINT ignored:", s.getsignal(s.SIGINT) == s.SIG_IGN)' &
wait $!
for i in $(seq "$JOBS"); do
    "$REPLAY" --loop --rate-scale 2 --wait-subscribers 0 "$RECORDING" >"out$i" 2>"err$i" &
    echo $! >"pid$i"
done
for i in $(seq "$JOBS"); do  # until each is playing: its "rows of" line, then a loop's worth
    for _ in $(seq 600); do grep -q 'rows of' "err$i" && break; sleep 0.05; done
done
sleep 1.2
for i in $(seq "$JOBS"); do kill -INT "$(cat "pid$i")"; done
for i in $(seq "$JOBS"); do wait "$(cat "pid$i")"; echo "status$i $?"; done
"""


@pytest.mark.ros
@pytest.mark.slow
def test_a_looping_replay_started_with_ampersand_stops_on_sigint(tmp_path):
    assert EXECUTABLES['iscm-replay'][0] == REPLAY_MODULE
    replay = shutil.which('iscm-replay', path=os.path.dirname(sys.executable))
    assert replay is not None, 'iscm-replay is not installed: run scripts/setup_venv.sh'
    env = isolated_environment(random_domain_id())
    env.update(PY=sys.executable, REPLAY=replay, RECORDING=RECORDING, JOBS=str(JOBS))
    result = subprocess.run(['bash', '-c', SCRIPT], cwd=tmp_path, env=env, text=True,
                            stdin=subprocess.DEVNULL, capture_output=True, timeout=120)
    assert 'SIGINT ignored: True' in result.stdout, \
        f'the background job did not start with SIGINT ignored:\n{result.stdout}'
    for job in range(1, JOBS + 1):
        err = (tmp_path / f'err{job}').read_text()
        out = (tmp_path / f'out{job}').read_text()
        assert f'status{job} 0' in result.stdout, f'job {job}: {result.stdout}\n{err}'
        assert 'Traceback' not in err and 'Error' not in err, err
        assert 'published' in out and ' 0 rows' not in out, out
