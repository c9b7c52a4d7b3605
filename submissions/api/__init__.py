"""Benchmark Solutions in the API: what the submission form and the BS page do, through the
same services (`submissions.services`) and selectors (`submissions.selectors`).

Who sees what is the selectors' answer everywhere, lists included: a draft is its owner's
only, a hidden BS its owner's, the reviewers' and the curators', a published one everyone's;
anything else is a 404, whether it exists or not. Who may change what is the services' answer
(403 `permission_denied` for another user's BS, 409 when the state does not allow it).

Creating a BS (`POST /api/v1/solutions/`) takes one multipart request:

- `details`: a JSON object (items 1–4, 9, 15 and the choices; see `SolutionDetailsSerializer`), with
  `"draft": false` (the default) to submit at once, all or nothing
  (`submission_create_complete`), or `"draft": true` for a private draft to fill file by file
  (`submission_create_draft`, all or nothing too);
- one file field per item, named by the item (`trajectory`, `rec`, `algorithm`, ...);
- SLE localization runs as file fields `sle_run_0`, `sle_run_1`, … with a JSON field
  `sle_runs` = `[{"dataset": "...", "kidnap": 1235676452.20854}, ...]` in the same order:
  entry i describes file `sle_run_i`.

A refused file is answered 400 `bad_file` with its field, file, line and reason, and the
message the form shows (`file:line: reason`); nothing of the request is stored.

`inputs` (what a request gives), `outputs` (what the API answers), `views` (HTTP to the
services and selectors and back; portal/api/urls.py routes them).
"""
