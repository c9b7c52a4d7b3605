openapi: 3.0.3
info:
  title: RAWSEEDS Benchmark Portal API
  version: 1.0.0
  description: 'Everything the portal''s pages do for a submitter: the catalog, the
    ground truth, the score table, Benchmark Solutions (create, upload, submit, publish,
    hide) and their scores. Authenticate with `Authorization: Token <key>` (make a
    token on your profile page, /accounts/profile/) or with the browser''s session.
    Every error is one JSON object under the key `error`, with the keys `code`, `message`,
    `field`, `file`, `line` and `reason`.'
paths:
  /api/v1/auth/token/:
    post:
      operationId: auth_token_create
      description: 'The answer holds the key, the only time it is shown: keep it.
        Use it as `Authorization: Token <key>`. Throttled per address.'
      summary: Make a personal API token from your username and password
      tags:
      - tokens
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/TokenRequestRequest'
          application/x-www-form-urlencoded:
            schema:
              $ref: '#/components/schemas/TokenRequestRequest'
        required: true
      responses:
        '201':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/NewToken'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/auth/tokens/:
    get:
      operationId: auth_tokens_list
      summary: Your tokens (never their keys)
      tags:
      - tokens
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '200':
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: '#/components/schemas/Token'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/auth/tokens/{id}/:
    delete:
      operationId: auth_tokens_destroy
      summary: Revoke one of your tokens
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - tokens
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '204':
          description: No response body
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/bps/:
    get:
      operationId: bps_list
      summary: 'The BPs of D4.1: the 7 SLAM BPs, mapping, localization, the 2 multi-robot
        BPs'
      tags:
      - catalog
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: '#/components/schemas/BP'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/bps/{key}/:
    get:
      operationId: bps_retrieve
      summary: One BP with its instances
      parameters:
      - in: path
        name: key
        schema:
          type: string
        required: true
      tags:
      - catalog
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/BPDetail'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/datasets/:
    get:
      operationId: datasets_list
      summary: The datasets
      tags:
      - catalog
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: '#/components/schemas/Dataset'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/datasets/{key}/:
    get:
      operationId: datasets_retrieve
      summary: One dataset with its BP instances and ground-truth series
      parameters:
      - in: path
        name: key
        schema:
          type: string
        required: true
      tags:
      - catalog
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/DatasetDetail'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/ground-truth/series/:
    get:
      operationId: ground_truth_series_list
      summary: Every ground-truth series (corner lists, poseGTs, relations, kidnaps)
      tags:
      - ground truth
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: '#/components/schemas/Series'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/ground-truth/series/{id}/:
    get:
      operationId: ground_truth_series_retrieve
      summary: One series with its versions (newest first) and their download links
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - ground truth
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SeriesDetail'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/ground-truth/series/{id}/versions/:
    post:
      operationId: ground_truth_series_versions_create
      description: 'The file is read by the scoring engine first: a bad one is refused
        (bad_file, with file, line and reason) and nothing is stored. Every version
        after the first needs a justification. The BSs the new version affects are
        re-scored by the workers; `rescoring` says which re-scoring to follow (null
        when none is affected).'
      summary: Store a new version of a series (curators), and start the re-scoring
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - ground truth
      requestBody:
        content:
          multipart/form-data:
            schema:
              $ref: '#/components/schemas/AmendRequest'
        required: true
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '201':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Amendment'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/instances/:
    get:
      operationId: instances_list
      summary: BP instances (a BP on a dataset), optionally of one BP or dataset
      parameters:
      - in: query
        name: bp
        schema:
          type: string
        description: A BP key, e.g. laser.
      - in: query
        name: dataset
        schema:
          type: string
        description: A dataset key.
      tags:
      - catalog
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: '#/components/schemas/Instance'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/quota/:
    get:
      operationId: quota_retrieve
      summary: Your submission quota of today
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Quota'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/rescorings/{id}/:
    get:
      operationId: rescorings_retrieve
      summary: Progress of a re-scoring, with each affected BS's figures before and
        after
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - ground truth
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Rescoring'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/:
    get:
      operationId: solutions_list
      description: Reviewers and curators get every submitted BS of every submitter
        (queued, scoring, failed, hidden, published) and their own drafts; the filters
        are the reviewer's list's (`/solutions/review/`).
      summary: The BSs you may see (published ones; yours; every submitted one for
        reviewers)
      parameters:
      - in: query
        name: bp
        schema:
          type: string
        description: Only this BP (key).
      - in: query
        name: dataset
        schema:
          type: string
        description: Only this dataset.
      - in: query
        name: mine
        schema:
          type: string
          enum:
          - '0'
          - '1'
        description: '1: only yours, drafts too.'
      - in: query
        name: order
        schema:
          type: string
          enum:
          - -submitted
          - submitted
        description: 'By the date submitted (default: newest created first).'
      - name: page
        required: false
        in: query
        description: A page number within the paginated result set.
        schema:
          type: integer
      - in: query
        name: q
        schema:
          type: string
        description: A text in the title or among the authors.
      - name: size
        required: false
        in: query
        description: Number of results to return per page.
        schema:
          type: integer
      - in: query
        name: status
        schema:
          type: string
          enum:
          - draft
          - failed
          - hidden
          - published
          - queued
          - scored
          - scoring
        description: 'A state: hidden is scored and not published; scored is both
          hidden and published.'
      - in: query
        name: submitter
        schema:
          type: string
        description: Only this submitter's (username).
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/PaginatedSolutionSummaryList'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
    post:
      operationId: solutions_create
      description: |-
        Multipart fields: `details` (JSON, see SolutionDetails, plus `draft`), one file field per item named by the item (`algorithm`, `source_code`, `full_output`, `output_format`, `features`, `associations`, `feature_procedure`, `trajectory`, `interpolation`, `rt_explanation`, `rec`, `sle_algorithm`), and SLE runs as file fields `sle_run_0`, `sle_run_1`, … described by the JSON field `sle_runs` = `[{"dataset", "kidnap"}, ...]` in the same order.

        With `draft` false the BS is stored and queued for scoring in one transaction, or nothing is stored (a missing item: 400 `incomplete`); this counts against the daily submission quota (429 once it is used up). With `draft` true a private draft is stored with the files given; add files with PUT .../files/{item}/, runs with POST .../runs/, then POST .../submit/.

        Send an `Idempotency-Key` (a uuid4, one per submission) and retry with the same key after a 503 or a lost connection: a key this user sent before with the same request answers that request's 201 again (the same BS, `Idempotent-Replayed: true`) and stores nothing, for SUBMISSION_REQUEST_KEY_RETENTION_S (a day).
      summary: 'Create a BS from one multipart request: submitted at once, or a draft'
      parameters:
      - in: header
        name: Idempotency-Key
        schema:
          type: string
        description: 1 to 255 printable ASCII characters (400 otherwise), e.g. a uuid4.
          Each user's keys are their own. The same key with other details or files
          is refused (422 idempotency_key_reused).
      tags:
      - solutions
      requestBody:
        content:
          multipart/form-data:
            schema:
              $ref: '#/components/schemas/NewSolutionRequest'
        required: true
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '201':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Solution'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '422':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          description: 'The Idempotency-Key came with another request before (idempotency_key_reused):
            nothing was stored.'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/{id}/:
    get:
      operationId: solutions_retrieve
      summary: 'One BS: details, items, runs and scores'
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Solution'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
    patch:
      operationId: solutions_partial_update
      summary: Change a draft's details (the keys given replace the stored ones)
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - solutions
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/PatchedSolutionDetailsRequest'
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Solution'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
    delete:
      operationId: solutions_destroy
      summary: Delete a draft
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '204':
          description: No response body
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/{id}/copy/:
    post:
      operationId: solutions_copy_create
      description: The draft has every detail, item file (copied, not shared) and
        SLE run of the BS, and `copied_from` names it. Only the BS's owner may copy
        it (403 for others who see it); a draft, queued or scoring BS is a conflict
        (409 not_copyable).
      summary: Copy your failed or scored BS into a new draft (the BS stays as it
        is)
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '201':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Solution'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/{id}/files/{item}/:
    get:
      operationId: solutions_files_retrieve
      summary: Download one item's file
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      - in: path
        name: item
        schema:
          type: string
          enum:
          - algorithm
          - associations
          - feature_procedure
          - features
          - full_output
          - interpolation
          - output_format
          - rec
          - rt_explanation
          - sle_algorithm
          - source_code
          - trajectory
        description: The item.
        required: true
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/octet-stream:
              schema:
                type: string
                format: binary
          description: The file, as an attachment.
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
    put:
      operationId: solutions_files_update
      description: 'The file is checked by the scoring engine''s readers before it
        is stored: a refused one is answered bad_file with its line and reason, and
        not stored.'
      summary: Store (or replace) one item's file in a draft
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      - in: path
        name: item
        schema:
          type: string
          enum:
          - algorithm
          - associations
          - feature_procedure
          - features
          - full_output
          - interpolation
          - output_format
          - rec
          - rt_explanation
          - sle_algorithm
          - source_code
          - trajectory
        description: The item.
        required: true
      tags:
      - solutions
      requestBody:
        content:
          multipart/form-data:
            schema:
              $ref: '#/components/schemas/FileUploadRequest'
        required: true
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/StoredFile'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/{id}/hide/:
    post:
      operationId: solutions_hide_create
      summary: 'Hide a BS: out of the score table (reviewers still see it)'
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Solution'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/{id}/publish/:
    post:
      operationId: solutions_publish_create
      summary: Publish a scored BS in the score table (it needs its ATE and REC)
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Solution'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/{id}/robots/{robot}/:
    get:
      operationId: solutions_robots_retrieve
      summary: Download one robot's trajectory of a multi-robot BS (R1 is 1)
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      - in: path
        name: robot
        schema:
          type: integer
        required: true
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/octet-stream:
              schema:
                type: string
                format: binary
          description: The file, as an attachment.
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/{id}/runs/:
    get:
      operationId: solutions_runs_list
      summary: A BS's SLE runs
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: '#/components/schemas/Run'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
    post:
      operationId: solutions_runs_create
      summary: Store one SLE localization run in a draft (replacing the same kidnap's)
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - solutions
      requestBody:
        content:
          multipart/form-data:
            schema:
              $ref: '#/components/schemas/RunUploadRequest'
        required: true
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '201':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Run'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/{id}/runs/{run}/:
    get:
      operationId: solutions_runs_retrieve
      summary: Download one SLE run's file
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      - in: path
        name: run
        schema:
          type: integer
        required: true
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/octet-stream:
              schema:
                type: string
                format: binary
          description: The file, as an attachment.
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/{id}/scores/{score}/arrays/:
    get:
      operationId: solutions_scores_arrays_retrieve
      description: 'The arrays stored with the score, by name (as `scoring.selectors.score_arrays`
        reads them): 1-D arrays as lists, 2-D ones (e.g. `estimate_xy`) as lists of
        rows; a non-finite number is null. Empty when the score has none.'
      summary: A score's per-item arrays (ATE per instant, RPE per relation, ...)
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      - in: path
        name: score
        schema:
          type: integer
        required: true
      tags:
      - scores
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                type: object
                additionalProperties:
                  type: array
                  items: {}
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/{id}/status/:
    get:
      operationId: solutions_status_retrieve
      summary: A BS's state (poll it while queued or scoring)
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Status'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/solutions/{id}/submit/:
    post:
      operationId: solutions_submit_create
      summary: 'Submit a draft: it is queued for scoring (counts against the daily
        quota)'
      parameters:
      - in: path
        name: id
        schema:
          type: integer
        required: true
      tags:
      - solutions
      security:
      - tokenAuth: []
      - cookieAuth: []
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Solution'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '409':
          description: The BS is in the wrong state (not_draft, not_scored, not_admissible,
            not_copyable).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '413':
          description: 'The request is above REQUEST_MAX_BYTES, or its JSON body above
            API_JSON_MAX_BYTES (too_large): refused before it was read.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '415':
          description: The body's content type is not one the endpoint reads.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
  /api/v1/table/:
    get:
      operationId: table_retrieve
      description: The parameters are the score table page's (/table/); the answer
        is the page's JSON export of the view, for one page of rows, with the groups'
        counts and bests over the whole view. Hidden BSs are in it for their owner,
        reviewers and curators.
      summary: The score table, as the page shows it to you
      parameters:
      - in: query
        name: bp
        schema:
          type: string
        description: Only this BP (key).
      - in: query
        name: dataset
        schema:
          type: string
        description: Only this dataset (key).
      - in: query
        name: environment
        schema:
          type: string
          enum:
          - indoor
          - mixed
          - outdoor
        description: Only this environment.
      - in: query
        name: group
        schema:
          type: array
          items:
            type: string
        description: 'Group by (0–2 levels, repeated or comma-separated): dataset,
          location, bp, sensors, environment.'
      - in: query
        name: location
        schema:
          type: string
        description: Only this location (key).
      - in: query
        name: page
        schema:
          type: integer
          minimum: 1
          maximum: 1000000
        description: A page past the last is the last.
      - in: query
        name: sensors
        schema:
          type: string
        description: Only these sensor streams, `+`-joined keys.
      - in: query
        name: size
        schema:
          type: integer
          minimum: 1
          maximum: 500
        description: Rows per page (default 50).
      - in: query
        name: sort
        schema:
          type: string
        description: A column key, `-key` for descending (default ate_mean); missing
          values sort last both ways.
      - in: query
        name: source
        schema:
          type: string
          enum:
          - extended
          - gps
          - groundtruth
        description: 'The poseGT source of the ATE column (default: each dataset''s
          headline); sorting and the groups'' bests follow it.'
      - in: query
        name: text
        schema:
          type: string
        description: In titles and authors.
      tags:
      - scores
      security:
      - tokenAuth: []
      - cookieAuth: []
      - {}
      responses:
        '200':
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Table'
          description: ''
        '400':
          description: 'Invalid input: a refused file (bad_file, with file, line and
            reason), a rule of the BS (its code), a bad parameter (invalid_parameter),
            a body that is not a JSON object or is nested more than 32 levels deep
            (parse_error).'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '401':
          description: No credentials where they are needed, or a bad or revoked token.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '403':
          description: 'Not allowed (permission_denied): another user''s BS, a curator''s
            or reviewer''s endpoint.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '404':
          description: No such object that you may see (not_found).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
        '429':
          description: 'Throttled: too many requests, or the daily submission quota
            is used up. Retry-After says in how many seconds to try again.'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
        '503':
          description: The portal's database is unreachable for a moment (unavailable);
            nothing of the request was stored. Retry-After says in how many seconds
            to try again.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Error'
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before trying again.
components:
  schemas:
    AmendRequest:
      type: object
      properties:
        file:
          type: string
          format: binary
          description: Any format the scoring engine reads for the kind.
        justification:
          type: string
          default: ''
          description: 'Required for every version after the first: what was wrong,
            how you know.'
      required:
      - file
    Amendment:
      type: object
      properties:
        version:
          $ref: '#/components/schemas/Version'
        diff:
          nullable: true
        rescoring:
          allOf:
          - $ref: '#/components/schemas/RescoringRef'
          nullable: true
      required:
      - diff
      - rescoring
      - version
    BP:
      type: object
      properties:
        key:
          type: string
          maxLength: 40
          pattern: ^[-a-zA-Z0-9_]+$
        name:
          type: string
          maxLength: 100
        description:
          type: string
        sensor_streams:
          type: array
          items:
            type: string
          description: The BP's sensor streams (keys).
        any_two_streams:
          type: boolean
          description: 'Multisensor: streams from more than one sensor.'
        mandatory_measures:
          type: array
          items:
            type: string
          description: 'The BP''s admissibility rule: measure keys, or a key with
            a condition on the dataset''s location: `me?corners` (where it has a mappingGT
            corner list), `ate?no-corners` (where it has none). An instance''s own
            list resolves it.'
        recommended_measures:
          type: array
          items:
            type: string
        instance_count:
          type: integer
      required:
      - instance_count
      - key
      - mandatory_measures
      - name
      - recommended_measures
      - sensor_streams
    BPDetail:
      type: object
      properties:
        key:
          type: string
          maxLength: 40
          pattern: ^[-a-zA-Z0-9_]+$
        name:
          type: string
          maxLength: 100
        description:
          type: string
        sensor_streams:
          type: array
          items:
            type: string
          description: The BP's sensor streams (keys).
        any_two_streams:
          type: boolean
          description: 'Multisensor: streams from more than one sensor.'
        mandatory_measures:
          type: array
          items:
            type: string
          description: 'The BP''s admissibility rule: measure keys, or a key with
            a condition on the dataset''s location: `me?corners` (where it has a mappingGT
            corner list), `ate?no-corners` (where it has none). An instance''s own
            list resolves it.'
        recommended_measures:
          type: array
          items:
            type: string
        instance_count:
          type: integer
        instances:
          type: array
          items:
            $ref: '#/components/schemas/Instance'
          readOnly: true
      required:
      - instance_count
      - instances
      - key
      - mandatory_measures
      - name
      - recommended_measures
      - sensor_streams
    Best:
      type: object
      properties:
        submission_id:
          type: integer
        title:
          type: string
        value:
          type: number
          format: double
      required:
      - submission_id
      - title
      - value
    BlankEnum:
      enum:
      - ''
    Citation:
      type: object
      properties:
        url:
          type: string
          format: uri
          description: 'The BS page: its permanent address.'
        key:
          type: string
          description: The BibTeX key.
        bibtex:
          type: string
        text:
          type: string
          description: The same as one line of plain text.
        gt_versions:
          type: array
          items:
            type: string
          description: The GT versions of its current scores.
        engine_versions:
          type: array
          items:
            type: string
          description: The engine versions of its current scores.
      required:
      - bibtex
      - engine_versions
      - gt_versions
      - key
      - text
      - url
    Component:
      type: object
      properties:
        order:
          type: integer
          description: 'The robot''s number: 1, 2, ...'
        dataset:
          type: string
          description: The component dataset.
        shift_s:
          type: number
          format: double
          description: 'Where its first pose falls on the common timeline, seconds
            (0 for all: the components start together).'
        range_m:
          type: number
          format: double
          description: Its sensing range in the check, metres.
      required:
      - dataset
      - order
      - range_m
      - shift_s
    Consistency:
      type: object
      properties:
        verdict:
          allOf:
          - $ref: '#/components/schemas/VerdictEnum'
          description: |-
            The latest check of D4.1's condition (at creation, then at each amendment of a component's poseGT); unchecked: it could not run (see note).

            * `consistent` - consistent
            * `inconsistent` - inconsistent
            * `unchecked` - unchecked
        checked_at:
          type: string
          format: date-time
          nullable: true
        conflicts:
          type: integer
          nullable: true
        window_s:
          type: number
          format: double
          nullable: true
        cell_m:
          type: number
          format: double
          nullable: true
        note:
          type: string
      required:
      - cell_m
      - checked_at
      - conflicts
      - note
      - verdict
      - window_s
    Contact:
      type: object
      properties:
        name:
          type: string
          maxLength: 150
        email:
          oneOf:
          - type: string
            format: email
          - type: string
            maxLength: 0
      required:
      - email
      - name
    ContactRequest:
      type: object
      properties:
        name:
          type: string
          maxLength: 150
        email:
          oneOf:
          - type: string
            format: email
          - type: string
            maxLength: 0
      required:
      - email
      - name
    Dataset:
      type: object
      properties:
        key:
          type: string
          description: The session name, e.g. Bicocca_2009-02-25b.
          maxLength: 60
        location:
          $ref: '#/components/schemas/LocationRef'
        environment:
          $ref: '#/components/schemas/EnvironmentEnum'
        duration_s:
          type: number
          format: double
          nullable: true
          description: Seconds; empty if unknown.
        description:
          type: string
        sensor_streams:
          type: array
          items:
            type: string
          description: The dataset's sensor streams (keys).
        pose_sources:
          type: array
          items:
            type: string
        headline_source:
          type: string
          nullable: true
          description: The poseGT source the headline scores use.
        synthetic:
          type: boolean
        multirobot:
          type: boolean
          description: 'A multi-robot dataset: its components, time-shifted (D4.1).'
        components:
          type: array
          items:
            $ref: '#/components/schemas/Component'
          description: A multi-robot dataset's components in order; empty otherwise.
        consistency:
          allOf:
          - $ref: '#/components/schemas/Consistency'
          nullable: true
          readOnly: true
      required:
      - components
      - consistency
      - environment
      - headline_source
      - key
      - location
      - multirobot
      - pose_sources
      - sensor_streams
    DatasetDetail:
      type: object
      properties:
        key:
          type: string
          description: The session name, e.g. Bicocca_2009-02-25b.
          maxLength: 60
        location:
          $ref: '#/components/schemas/LocationRef'
        environment:
          $ref: '#/components/schemas/EnvironmentEnum'
        duration_s:
          type: number
          format: double
          nullable: true
          description: Seconds; empty if unknown.
        description:
          type: string
        sensor_streams:
          type: array
          items:
            type: string
          description: The dataset's sensor streams (keys).
        pose_sources:
          type: array
          items:
            type: string
        headline_source:
          type: string
          nullable: true
          description: The poseGT source the headline scores use.
        synthetic:
          type: boolean
        multirobot:
          type: boolean
          description: 'A multi-robot dataset: its components, time-shifted (D4.1).'
        components:
          type: array
          items:
            $ref: '#/components/schemas/Component'
          description: A multi-robot dataset's components in order; empty otherwise.
        consistency:
          allOf:
          - $ref: '#/components/schemas/Consistency'
          nullable: true
          readOnly: true
        instances:
          type: array
          items:
            $ref: '#/components/schemas/DatasetInstance'
          readOnly: true
        ground_truth:
          type: array
          items:
            $ref: '#/components/schemas/SeriesRef'
          readOnly: true
        time_span:
          allOf:
          - $ref: '#/components/schemas/TimeSpan'
          nullable: true
          readOnly: true
      required:
      - components
      - consistency
      - environment
      - ground_truth
      - headline_source
      - instances
      - key
      - location
      - multirobot
      - pose_sources
      - sensor_streams
      - time_span
    DatasetInstance:
      type: object
      properties:
        key:
          type: string
          description: '`bp/dataset`.'
        bp:
          type: string
        bp_name:
          type: string
        dataset:
          type: string
        location:
          type: string
        environment:
          type: string
        mandatory_measures:
          type: array
          items:
            type: string
          readOnly: true
          description: 'The measures a BS of this instance needs a good score of to
            be admissible: the BP''s rule on this dataset (mapping: ME where the location
            has a corner list, else ATE).'
        cannot_be_scored:
          type: string
          nullable: true
          readOnly: true
          description: Why no BS of this instance can be scored yet (ground truth
            its mandatory measures need is missing), as the portal's review page says
            it; null when it can.
      required:
      - bp
      - bp_name
      - cannot_be_scored
      - dataset
      - environment
      - key
      - location
      - mandatory_measures
    EnvironmentEnum:
      enum:
      - indoor
      - mixed
      - outdoor
      type: string
      description: |-
        * `indoor` - indoor
        * `mixed` - mixed
        * `outdoor` - outdoor
    Error:
      type: object
      properties:
        error:
          $ref: '#/components/schemas/ErrorDetail'
      required:
      - error
    ErrorDetail:
      type: object
      properties:
        code:
          type: string
          description: Machine-readable, e.g. bad_file, not_draft.
        message:
          type: string
          description: The text the portal's pages show.
        field:
          type: string
          nullable: true
          description: The input concerned.
        file:
          type: string
          nullable: true
          description: A refused file's name.
        line:
          type: integer
          nullable: true
          description: Its line, from 1.
        reason:
          type: string
          nullable: true
          description: Why it was refused.
        errors:
          type: array
          items:
            $ref: '#/components/schemas/Problem'
          description: 'Details that break several rules: every problem (field and
            message); `message` joins them, `field` is the first one''s.'
      required:
      - code
      - field
      - file
      - line
      - message
      - reason
    FigureChange:
      type: object
      properties:
        name:
          type: string
        before:
          type: number
          format: double
          nullable: true
        after:
          type: number
          format: double
          nullable: true
        changed:
          type: boolean
      required:
      - after
      - before
      - changed
      - name
    FileUploadRequest:
      type: object
      properties:
        file:
          type: string
          format: binary
      required:
      - file
    GTVersionRef:
      type: object
      properties:
        series:
          type: integer
        number:
          type: integer
        id:
          type: integer
        kind:
          type: string
          description: corners, pose, relations or kidnaps.
        source:
          type: string
          description: The poseGT source (pose only, else empty).
        subject:
          type: string
          description: The dataset (or, for corners, the location).
        label:
          type: string
          description: 'The version named for people: `Bicocca_2009-02-25b GT-extended
            poseGT v1`.'
      required:
      - id
      - kind
      - label
      - number
      - series
      - source
      - subject
    GivenMapEnum:
      enum:
      - mapping-gt
      - own
      type: string
      description: |-
        * `` - not solved in a given map
        * `mapping-gt` - the mappingGT drawings of the location (item 9)
        * `own` - a map the BS supplies (item 10)
    Group:
      type: object
      properties:
        field:
          type: string
        key:
          type: string
        label:
          type: string
        count:
          type: integer
        best:
          type: object
          additionalProperties:
            $ref: '#/components/schemas/Best'
        groups:
          type: array
          items:
            $ref: '#/components/schemas/InnerGroup'
          description: The inner level, when grouped twice.
      required:
      - best
      - count
      - field
      - groups
      - key
      - label
    InnerGroup:
      type: object
      properties:
        field:
          type: string
        key:
          type: string
        label:
          type: string
        count:
          type: integer
        best:
          type: object
          additionalProperties:
            $ref: '#/components/schemas/Best'
        groups:
          type: array
          items:
            type: object
            additionalProperties: {}
          description: Always empty.
      required:
      - best
      - count
      - field
      - groups
      - key
      - label
    Instance:
      type: object
      properties:
        key:
          type: string
          description: '`bp/dataset`.'
        bp:
          type: string
        bp_name:
          type: string
        dataset:
          type: string
        location:
          type: string
        environment:
          type: string
        mandatory_measures:
          type: array
          items:
            type: string
          readOnly: true
          description: 'The measures a BS of this instance needs a good score of to
            be admissible: the BP''s rule on this dataset (mapping: ME where the location
            has a corner list, else ATE).'
      required:
      - bp
      - bp_name
      - dataset
      - environment
      - key
      - location
      - mandatory_measures
    ItemEnum:
      enum:
      - algorithm
      - source_code
      - full_output
      - output_format
      - features
      - associations
      - feature_procedure
      - trajectory
      - interpolation
      - rt_explanation
      - rec
      - sle_algorithm
      type: string
      description: |-
        * `algorithm` - algorithm
        * `source_code` - source_code
        * `full_output` - full_output
        * `output_format` - output_format
        * `features` - features
        * `associations` - associations
        * `feature_procedure` - feature_procedure
        * `trajectory` - trajectory
        * `interpolation` - interpolation
        * `rt_explanation` - rt_explanation
        * `rec` - rec
        * `sle_algorithm` - sle_algorithm
    ItemFile:
      type: object
      properties:
        name:
          type: string
          description: The file name the submitter gave.
        size:
          type: integer
        sha256:
          type: string
        content_type:
          type: string
          description: As detected from the content.
        uploaded_at:
          type: string
          format: date-time
        download_url:
          type: string
          format: uri
      required:
      - content_type
      - download_url
      - name
      - sha256
      - size
      - uploaded_at
    KindEnum:
      enum:
      - corners
      - pose
      - relations
      - kidnaps
      type: string
      description: |-
        * `corners` - mappingGT corner list
        * `pose` - poseGT
        * `relations` - RPE relations
        * `kidnaps` - SLE kidnap timestamps
    LocationRef:
      type: object
      properties:
        key:
          type: string
        name:
          type: string
        synthetic:
          type: boolean
      required:
      - key
      - name
      - synthetic
    Missing:
      type: object
      properties:
        item:
          type: string
        reason:
          type: string
      required:
      - item
      - reason
    NewSolutionRequest:
      type: object
      description: 'A new BS: its details, a file per item, its SLE runs.'
      properties:
        details:
          type: string
          minLength: 1
          description: 'A JSON object: the fields of SolutionDetails, and draft (boolean).'
        algorithm:
          type: string
          format: binary
          description: Item 5 · algorithm and its settings.
        source_code:
          type: string
          format: binary
          description: Item 6 · source code (optional).
        full_output:
          type: string
          format: binary
          description: Item 7 · full output of the algorithm.
        output_format:
          type: string
          format: binary
          description: Item 8 · format of the full output.
        features:
          type: string
          format: binary
          description: Item 10 · map features (id x y).
        associations:
          type: string
          format: binary
          description: Item 11 · associations (gt_id rec_id).
        feature_procedure:
          type: string
          format: binary
          description: Item 12 · how the features were derived.
        trajectory:
          type: string
          format: binary
          description: Item 13 · trajectory (timestamp x y theta).
        interpolation:
          type: string
          format: binary
          description: Item 14 · how poses were interpolated.
        rt_explanation:
          type: string
          format: binary
          description: Item 15 · how RT was determined.
        rec:
          type: string
          format: binary
          description: Item REC running times (timestamp running_time).
        sle_algorithm:
          type: string
          format: binary
          description: Item SLE · the localization algorithm.
        sle_runs:
          type: string
          minLength: 1
          description: 'JSON: [{"dataset": "...", "kidnap": 1235676452.20854}, ...];
            entry i describes the file field sle_run_i.'
        sle_run_0:
          type: string
          format: binary
          description: The first SLE run's file (then sle_run_1, ...).
        robots:
          type: string
          minLength: 1
          description: 'A multi-robot BS: JSON [{"component": "R1", "rt": {...}},
            ...]; entry i describes the file field robot_i, that robot''s trajectory
            (item 13).'
        robot_0:
          type: string
          format: binary
          description: The first robot's trajectory (then robot_1, ...).
      required:
      - details
    NewToken:
      type: object
      properties:
        id:
          type: integer
        name:
          type: string
        token:
          type: string
          description: 'The key: shown this once, never stored.'
      required:
      - id
      - name
      - token
    NullEnum:
      enum:
      - null
    PaginatedSolutionSummaryList:
      type: object
      required:
      - count
      - results
      properties:
        count:
          type: integer
          example: 123
        next:
          type: string
          nullable: true
          format: uri
          example: http://api.example.org/accounts/?page=4
        previous:
          type: string
          nullable: true
          format: uri
          example: http://api.example.org/accounts/?page=2
        results:
          type: array
          items:
            $ref: '#/components/schemas/SolutionSummary'
    PatchedSolutionDetailsRequest:
      type: object
      description: |-
        Items 1–4, 9, 15 and the choices: what the form's Details, Method and Map steps ask.
        The rules (a title, an author, streams that fit the BP, ...) are the services'.
      properties:
        title:
          type: string
          description: Item 1.
          maxLength: 200
        authors:
          type: array
          items:
            type: string
            maxLength: 200
          description: Item 2.
        corresponding:
          allOf:
          - $ref: '#/components/schemas/ContactRequest'
          description: 'Item 3: the corresponding author.'
        faculty:
          allOf:
          - $ref: '#/components/schemas/ContactRequest'
          nullable: true
          description: 'Item 3: a faculty person.'
        bp:
          type: string
          minLength: 1
          description: 'Item 4: the BP''s key, e.g. laser.'
        dataset:
          type: string
          minLength: 1
          description: 'Item 4: the dataset''s key.'
        sensors:
          type: array
          items:
            type: string
            minLength: 1
            maxLength: 40
          description: The sensor streams used (keys).
        scale_known:
          type: boolean
          default: true
        features_derived:
          type: boolean
          default: false
          description: Item 12 applies.
        trajectory_interpolated:
          type: boolean
          default: false
          description: Item 14.
        rt:
          allOf:
          - $ref: '#/components/schemas/RTRequest'
          nullable: true
        mapping_gt_version:
          type: integer
          maximum: 2147483647
          minimum: 1
          nullable: true
          description: 'Item 9: the number of the location''s mappingGT version.'
        given_map:
          default: ''
          description: |-
            Self-localization only (required there): the map the robot localized in. mapping-gt: the mappingGT drawings, whose version is mapping_gt_version (item 9); items 10 and 11 are then not applicable and ME is not computed. own: a map the BS supplies, as item 10 (with item 11, ME is computed). Blank for every other BP.

            * `` - not solved in a given map
            * `mapping-gt` - the mappingGT drawings of the location (item 9)
            * `own` - a map the BS supplies (item 10)
          oneOf:
          - $ref: '#/components/schemas/GivenMapEnum'
          - $ref: '#/components/schemas/BlankEnum'
    PoseCover:
      type: object
      properties:
        source:
          type: string
          description: 'The poseGT source: groundtruth, gps, extended.'
        label:
          type: string
        start:
          type: number
          format: double
          description: Unix seconds.
        end:
          type: number
          format: double
          description: Unix seconds.
        segments:
          type: array
          items:
            type: array
            items:
              type: number
              format: double
            maxItems: 3
            minItems: 3
          description: 'Covered segments [first, last, poses]: runs of poseGT timestamps
            no more than 1 s apart (Unix seconds).'
      required:
      - end
      - label
      - segments
      - source
      - start
    PoseSourceEnum:
      enum:
      - groundtruth
      - gps
      - extended
      type: string
      description: |-
        * `groundtruth` - external laser and camera systems (GROUNDTRUTH)
        * `gps` - RTK-GPS
        * `extended` - extended GT from onboard laser scan matching (not independent)
    Problem:
      type: object
      properties:
        field:
          type: string
          nullable: true
          description: The input concerned.
        message:
          type: string
          description: The text the form shows beside that input.
      required:
      - field
      - message
    Progress:
      type: object
      properties:
        total:
          type: integer
        done:
          type: integer
        failed:
          type: integer
        running:
          type: integer
        pending:
          type: integer
        finished:
          type: boolean
      required:
      - done
      - failed
      - finished
      - pending
      - running
      - total
    Quota:
      type: object
      properties:
        limit:
          type: integer
          description: BSs a user may submit per UTC day.
        used:
          type: integer
          description: Submitted today, not failed.
        remaining:
          type: integer
        resets_at:
          type: string
          format: date-time
          description: The next UTC midnight.
      required:
      - limit
      - remaining
      - resets_at
      - used
    RT:
      type: object
      properties:
        source:
          allOf:
          - $ref: '#/components/schemas/RTSourceEnum'
          description: |-
            Item 15: how RT(1st pose → GT frame) was found.

            * `value` - value
            * `fit-trajectory` - fit-trajectory
            * `fit-corners` - fit-corners
        x:
          type: number
          format: double
          nullable: true
          description: m (source value)
        y:
          type: number
          format: double
          nullable: true
          description: m (source value)
        theta:
          type: number
          format: double
          nullable: true
          description: rad
      required:
      - source
    RTRequest:
      type: object
      properties:
        source:
          allOf:
          - $ref: '#/components/schemas/RTSourceEnum'
          description: |-
            Item 15: how RT(1st pose → GT frame) was found.

            * `value` - value
            * `fit-trajectory` - fit-trajectory
            * `fit-corners` - fit-corners
        x:
          type: number
          format: double
          nullable: true
          description: m (source value)
        y:
          type: number
          format: double
          nullable: true
          description: m (source value)
        theta:
          type: number
          format: double
          nullable: true
          description: rad
      required:
      - source
    RTSourceEnum:
      enum:
      - value
      - fit-trajectory
      - fit-corners
      type: string
      description: |-
        * `value` - value
        * `fit-trajectory` - fit-trajectory
        * `fit-corners` - fit-corners
    ReasonEnum:
      enum:
      - amendment
      - engine
      type: string
      description: |-
        * `amendment` - ground-truth amendment
        * `engine` - engine upgrade
    Rescoring:
      type: object
      properties:
        id:
          type: integer
        reason:
          allOf:
          - $ref: '#/components/schemas/ReasonEnum'
          description: |-
            amendment: a new ground-truth version (`version`); engine: an engine upgrade (`engine_version`, the engine the BSs are re-scored with; `version` is null).

            * `amendment` - ground-truth amendment
            * `engine` - engine upgrade
        version:
          allOf:
          - $ref: '#/components/schemas/VersionRef'
          nullable: true
        engine_version:
          type: string
        started_by:
          type: string
        created_at:
          type: string
          format: date-time
        progress:
          $ref: '#/components/schemas/Progress'
        rows:
          type: array
          items:
            $ref: '#/components/schemas/RescoringRow'
      required:
      - created_at
      - engine_version
      - id
      - progress
      - reason
      - rows
      - started_by
      - version
    RescoringRef:
      type: object
      properties:
        id:
          type: integer
        total:
          type: integer
          description: BSs affected.
      required:
      - id
      - total
    RescoringRow:
      type: object
      properties:
        submission_id:
          type: integer
        title:
          type: string
        bp:
          type: string
        dataset:
          type: string
        status:
          type: string
        attempts:
          type: integer
        message:
          type: string
        finished_at:
          type: string
          format: date-time
          nullable: true
        figures:
          type: array
          items:
            $ref: '#/components/schemas/FigureChange'
        rank_before:
          type: integer
          nullable: true
        rank_after:
          type: integer
          nullable: true
      required:
      - attempts
      - bp
      - dataset
      - figures
      - finished_at
      - message
      - rank_after
      - rank_before
      - status
      - submission_id
      - title
    Robot:
      type: object
      description: A multi-robot BS's trajectory of one component, with its item 15.
      properties:
        component:
          type: string
          description: 'The robot: R1 <dataset>, R2 <dataset>, ...'
        name:
          type: string
        size:
          type: integer
        sha256:
          type: string
        download_url:
          type: string
          format: uri
          description: The trajectory file.
        rt:
          type: object
          additionalProperties: {}
          description: 'Item 15: source, and x, y, theta for a value.'
      required:
      - component
      - download_url
      - name
      - rt
      - sha256
      - size
    Run:
      type: object
      properties:
        id:
          type: integer
        dataset:
          type: string
        kidnap:
          type: number
          format: double
        name:
          type: string
        size:
          type: integer
        sha256:
          type: string
        download_url:
          type: string
          format: uri
      required:
      - dataset
      - download_url
      - id
      - kidnap
      - name
      - sha256
      - size
    RunUploadRequest:
      type: object
      properties:
        file:
          type: string
          format: binary
          description: The localization trajectory.
        dataset:
          type: string
          minLength: 1
        kidnap:
          type: number
          format: double
      required:
      - dataset
      - file
      - kidnap
    ScoreHistory:
      type: object
      properties:
        score_id:
          type: integer
        measure:
          type: string
        gt_source:
          type: string
        gt_versions:
          type: array
          items:
            $ref: '#/components/schemas/GTVersionRef'
        engine_version:
          type: string
        headline:
          type: boolean
        current:
          type: boolean
          description: 'Against the current version of every GT series it used: the
            score `scores_by_source` shows for its measure and poseGT source (any
            source).'
        ok:
          type: boolean
        created_at:
          type: string
          format: date-time
        arrays_url:
          type: string
          format: uri
      required:
      - arrays_url
      - created_at
      - current
      - engine_version
      - gt_source
      - gt_versions
      - headline
      - measure
      - ok
      - score_id
    Series:
      type: object
      properties:
        id:
          type: integer
          readOnly: true
        kind:
          $ref: '#/components/schemas/KindEnum'
        label:
          type: string
        location:
          type: string
          nullable: true
        dataset:
          type: string
          nullable: true
        source:
          description: |-
            poseGT only.

            * `groundtruth` - external laser and camera systems (GROUNDTRUTH)
            * `gps` - RTK-GPS
            * `extended` - extended GT from onboard laser scan matching (not independent)
          oneOf:
          - $ref: '#/components/schemas/PoseSourceEnum'
          - $ref: '#/components/schemas/BlankEnum'
        version_count:
          type: integer
        current_version:
          type: integer
          nullable: true
      required:
      - current_version
      - id
      - kind
      - label
      - version_count
    SeriesDetail:
      type: object
      properties:
        id:
          type: integer
          readOnly: true
        kind:
          $ref: '#/components/schemas/KindEnum'
        label:
          type: string
        location:
          type: string
          nullable: true
        dataset:
          type: string
          nullable: true
        source:
          description: |-
            poseGT only.

            * `groundtruth` - external laser and camera systems (GROUNDTRUTH)
            * `gps` - RTK-GPS
            * `extended` - extended GT from onboard laser scan matching (not independent)
          oneOf:
          - $ref: '#/components/schemas/PoseSourceEnum'
          - $ref: '#/components/schemas/BlankEnum'
        version_count:
          type: integer
        current_version:
          type: integer
          nullable: true
        versions:
          type: array
          items:
            $ref: '#/components/schemas/Version'
          readOnly: true
          description: Newest first.
      required:
      - current_version
      - id
      - kind
      - label
      - version_count
      - versions
    SeriesRef:
      type: object
      properties:
        id:
          type: integer
        kind:
          type: string
        source:
          type: string
        current_version:
          type: integer
          nullable: true
      required:
      - current_version
      - id
      - kind
      - source
    Solution:
      type: object
      properties:
        id:
          type: integer
        title:
          type: string
        authors:
          type: array
          items:
            type: string
        status:
          $ref: '#/components/schemas/StatusEnum'
        published:
          type: boolean
        bp:
          type: string
        dataset:
          type: string
        location:
          type: string
        created_at:
          type: string
          format: date-time
        updated_at:
          type: string
          format: date-time
        submitted_at:
          type: string
          format: date-time
          nullable: true
        scored_at:
          type: string
          format: date-time
          nullable: true
        is_owner:
          type: boolean
          readOnly: true
        url:
          type: string
          readOnly: true
          description: This BS in the API.
        page_url:
          type: string
          readOnly: true
          description: Its page in the portal.
        failure:
          type: string
          description: Why scoring failed.
        failure_notice:
          type: string
          description: 'A failed BS: the reason, and that it will not be retried (copy
            it).'
        copied_from:
          type: integer
          nullable: true
          description: The BS this one was copied from.
        current_measure:
          type: string
        attempts:
          type: integer
        details:
          allOf:
          - $ref: '#/components/schemas/SolutionDetails'
          readOnly: true
        items:
          type: object
          additionalProperties:
            $ref: '#/components/schemas/ItemFile'
          readOnly: true
        runs:
          type: array
          items:
            $ref: '#/components/schemas/Run'
          readOnly: true
        robots:
          type: array
          items:
            $ref: '#/components/schemas/Robot'
          readOnly: true
        missing:
          type: array
          items:
            $ref: '#/components/schemas/Missing'
          readOnly: true
        scores:
          type: object
          additionalProperties:
            type: object
            description: The engine's summary exactly as `python -m scoring` prints
              it, with what the score was computed against. `error` says why a measure
              could not be computed (its summary keys are then absent).
            properties:
              gt_source:
                type: string
                nullable: true
              gt_source_name:
                type: string
                nullable: true
                description: 'The source as RAWSEEDS names it: GROUNDTRUTH, GT-extended,
                  RTK-GPS.'
              gt_versions:
                type: array
                items:
                  type: object
                  properties:
                    series:
                      type: integer
                    number:
                      type: integer
                    id:
                      type: integer
                    kind:
                      type: string
                    source:
                      type: string
                    subject:
                      type: string
                    label:
                      type: string
                  required:
                  - series
                  - number
                  - id
                  - kind
                  - source
                  - subject
                  - label
              engine_version:
                type: string
              score_id:
                type: integer
              error:
                type: string
                nullable: true
              arrays_url:
                type: string
                format: uri
            required:
            - gt_versions
            - engine_version
            - score_id
            - error
            - arrays_url
            additionalProperties: true
          readOnly: true
        scores_by_source:
          type: object
          description: The current score of each measure against each poseGT source
            (ATE against GROUNDTRUTH and GT-extended, ...), by measure then source;
            ME and REC, which need no poseGT, under the source "".
          additionalProperties:
            type: object
            additionalProperties:
              type: object
              description: The engine's summary exactly as `python -m scoring` prints
                it, with what the score was computed against. `error` says why a measure
                could not be computed (its summary keys are then absent).
              properties:
                gt_source:
                  type: string
                  nullable: true
                gt_source_name:
                  type: string
                  nullable: true
                  description: 'The source as RAWSEEDS names it: GROUNDTRUTH, GT-extended,
                    RTK-GPS.'
                gt_versions:
                  type: array
                  items:
                    type: object
                    properties:
                      series:
                        type: integer
                      number:
                        type: integer
                      id:
                        type: integer
                      kind:
                        type: string
                      source:
                        type: string
                      subject:
                        type: string
                      label:
                        type: string
                    required:
                    - series
                    - number
                    - id
                    - kind
                    - source
                    - subject
                    - label
                engine_version:
                  type: string
                score_id:
                  type: integer
                error:
                  type: string
                  nullable: true
                arrays_url:
                  type: string
                  format: uri
              required:
              - gt_versions
              - engine_version
              - score_id
              - error
              - arrays_url
              additionalProperties: true
          readOnly: true
        score_history:
          type: array
          items:
            $ref: '#/components/schemas/ScoreHistory'
          readOnly: true
        citation:
          allOf:
          - $ref: '#/components/schemas/Citation'
          nullable: true
          readOnly: true
      required:
      - attempts
      - authors
      - bp
      - citation
      - copied_from
      - created_at
      - current_measure
      - dataset
      - details
      - failure
      - failure_notice
      - id
      - is_owner
      - items
      - location
      - missing
      - page_url
      - published
      - robots
      - runs
      - score_history
      - scored_at
      - scores
      - scores_by_source
      - status
      - submitted_at
      - title
      - updated_at
      - url
    SolutionDetails:
      type: object
      description: |-
        Items 1–4, 9, 15 and the choices: what the form's Details, Method and Map steps ask.
        The rules (a title, an author, streams that fit the BP, ...) are the services'.
      properties:
        title:
          type: string
          description: Item 1.
          maxLength: 200
        authors:
          type: array
          items:
            type: string
            maxLength: 200
          description: Item 2.
        corresponding:
          allOf:
          - $ref: '#/components/schemas/Contact'
          description: 'Item 3: the corresponding author.'
        faculty:
          allOf:
          - $ref: '#/components/schemas/Contact'
          nullable: true
          description: 'Item 3: a faculty person.'
        bp:
          type: string
          description: 'Item 4: the BP''s key, e.g. laser.'
        dataset:
          type: string
          description: 'Item 4: the dataset''s key.'
        sensors:
          type: array
          items:
            type: string
            maxLength: 40
          description: The sensor streams used (keys).
        scale_known:
          type: boolean
          default: true
        features_derived:
          type: boolean
          default: false
          description: Item 12 applies.
        trajectory_interpolated:
          type: boolean
          default: false
          description: Item 14.
        rt:
          allOf:
          - $ref: '#/components/schemas/RT'
          nullable: true
        mapping_gt_version:
          type: integer
          maximum: 2147483647
          minimum: 1
          nullable: true
          description: 'Item 9: the number of the location''s mappingGT version.'
        given_map:
          default: ''
          description: |-
            Self-localization only (required there): the map the robot localized in. mapping-gt: the mappingGT drawings, whose version is mapping_gt_version (item 9); items 10 and 11 are then not applicable and ME is not computed. own: a map the BS supplies, as item 10 (with item 11, ME is computed). Blank for every other BP.

            * `` - not solved in a given map
            * `mapping-gt` - the mappingGT drawings of the location (item 9)
            * `own` - a map the BS supplies (item 10)
          oneOf:
          - $ref: '#/components/schemas/GivenMapEnum'
          - $ref: '#/components/schemas/BlankEnum'
      required:
      - authors
      - bp
      - corresponding
      - dataset
      - sensors
      - title
    SolutionSummary:
      type: object
      properties:
        id:
          type: integer
        title:
          type: string
        authors:
          type: array
          items:
            type: string
        status:
          $ref: '#/components/schemas/StatusEnum'
        published:
          type: boolean
        bp:
          type: string
        dataset:
          type: string
        location:
          type: string
        created_at:
          type: string
          format: date-time
        updated_at:
          type: string
          format: date-time
        submitted_at:
          type: string
          format: date-time
          nullable: true
        scored_at:
          type: string
          format: date-time
          nullable: true
        is_owner:
          type: boolean
          readOnly: true
        url:
          type: string
          readOnly: true
          description: This BS in the API.
        page_url:
          type: string
          readOnly: true
          description: Its page in the portal.
      required:
      - authors
      - bp
      - created_at
      - dataset
      - id
      - is_owner
      - location
      - page_url
      - published
      - scored_at
      - status
      - submitted_at
      - title
      - updated_at
      - url
    Status:
      type: object
      properties:
        id:
          type: integer
        status:
          $ref: '#/components/schemas/StatusEnum'
        current_measure:
          type: string
          description: While scoring.
        attempts:
          type: integer
        failure:
          type: string
        message:
          type: string
          description: 'The state in words; for a failed BS the reason, and that no
            retry is coming: copy it into a new draft (POST .../copy/), fix it and
            submit again.'
      required:
      - attempts
      - current_measure
      - failure
      - id
      - message
      - status
    StatusEnum:
      enum:
      - draft
      - queued
      - scoring
      - scored
      - failed
      type: string
      description: |-
        * `draft` - draft
        * `queued` - queued
        * `scoring` - scoring
        * `scored` - scored
        * `failed` - failed
    StoredFile:
      type: object
      properties:
        name:
          type: string
          description: The file name the submitter gave.
        size:
          type: integer
        sha256:
          type: string
        content_type:
          type: string
          description: As detected from the content.
        uploaded_at:
          type: string
          format: date-time
        download_url:
          type: string
          format: uri
        item:
          $ref: '#/components/schemas/ItemEnum'
      required:
      - content_type
      - download_url
      - item
      - name
      - sha256
      - size
      - uploaded_at
    Table:
      type: object
      properties:
        view:
          $ref: '#/components/schemas/TableView'
        total:
          type: integer
          description: Rows in the whole filtered view.
        exported:
          type: integer
          description: Rows in this answer (this page's).
        truncated:
          type: boolean
        columns:
          type: array
          items:
            $ref: '#/components/schemas/TableColumn'
        vector_items:
          $ref: '#/components/schemas/VectorItems'
        rows:
          type: array
          items:
            $ref: '#/components/schemas/TableRow'
        groups:
          type: array
          items:
            $ref: '#/components/schemas/Group'
          description: The whole view's groups, with counts, bests.
        best:
          type: object
          additionalProperties:
            $ref: '#/components/schemas/Best'
          description: The view's bests.
        page:
          type: integer
        size:
          type: integer
        num_pages:
          type: integer
      required:
      - best
      - columns
      - exported
      - groups
      - num_pages
      - page
      - rows
      - size
      - total
      - truncated
      - vector_items
      - view
    TableColumn:
      type: object
      properties:
        key:
          type: string
        label:
          type: string
        unit:
          type: string
        lower_is_better:
          type: boolean
          nullable: true
        vector:
          type: string
          nullable: true
      required:
      - key
      - label
      - lower_is_better
      - unit
      - vector
    TableRow:
      type: object
      description: 'A BS''s row: its headline figures and their D4.1 vectors.'
      properties:
        submission_id:
          type: integer
        title:
          type: string
        authors:
          type: string
        bp:
          type: string
        bp_name:
          type: string
        dataset:
          type: string
        location:
          type: string
        environment:
          type: string
        sensors:
          type: array
          items:
            type: string
        ate_mean:
          type: number
          format: double
          nullable: true
          description: ATE mean
        rpe_translation:
          type: number
          format: double
          nullable: true
          description: RPE transl.
        rpe_rotation:
          type: number
          format: double
          nullable: true
          description: RPE rot.
        me_mean:
          type: number
          format: double
          nullable: true
          description: ME mean
        sle_mean:
          type: number
          format: double
          nullable: true
          description: SLE mean
        rec_realtime_factor:
          type: number
          format: double
          nullable: true
          description: REC real-time factor
        ate_source:
          type: string
          nullable: true
          description: The poseGT source of ate_mean.
        ate_by_source:
          type: object
          additionalProperties:
            type: number
            format: double
            nullable: true
          description: 'The ATE mean against each poseGT source (null: none there).'
        rec_shape:
          type: string
          nullable: true
        admissible:
          type: boolean
        submitted_at:
          type: string
          format: date-time
          nullable: true
        gt_versions:
          type: array
          items:
            type: string
        vectors:
          type: object
          additionalProperties:
            type: array
            items: {}
        hidden:
          type: boolean
        rescoring:
          type: boolean
      required:
      - admissible
      - ate_by_source
      - ate_mean
      - ate_source
      - authors
      - bp
      - bp_name
      - dataset
      - environment
      - gt_versions
      - hidden
      - location
      - me_mean
      - rec_realtime_factor
      - rec_shape
      - rescoring
      - rpe_rotation
      - rpe_translation
      - sensors
      - sle_mean
      - submission_id
      - submitted_at
      - title
      - vectors
    TableView:
      type: object
      properties:
        group_by:
          type: array
          items:
            type: string
        sort:
          type: string
        filters:
          type: object
          additionalProperties:
            type: string
        source:
          nullable: true
          description: |-
            ATE's poseGT source; null: headline.

            * `groundtruth` - groundtruth
            * `gps` - gps
            * `extended` - extended
          oneOf:
          - $ref: '#/components/schemas/TableViewSourceEnum'
          - $ref: '#/components/schemas/NullEnum'
      required:
      - filters
      - group_by
      - sort
      - source
    TableViewSourceEnum:
      enum:
      - groundtruth
      - gps
      - extended
      type: string
      description: |-
        * `groundtruth` - groundtruth
        * `gps` - gps
        * `extended` - extended
    TimeSpan:
      type: object
      properties:
        start:
          type: number
          format: double
          description: The first pose of the dataset's poseGTs, Unix s.
        end:
          type: number
          format: double
          description: The last pose of the dataset's poseGTs, Unix s.
        pose_ground_truth:
          type: array
          items:
            $ref: '#/components/schemas/PoseCover'
          description: The current poseGT of each source, the headline (ATE's) first.
      required:
      - end
      - pose_ground_truth
      - start
    Token:
      type: object
      properties:
        id:
          type: integer
          readOnly: true
        name:
          type: string
          description: What the owner calls it (a machine...).
          maxLength: 100
        prefix:
          type: string
          description: The key's first 8 characters.
          maxLength: 8
        created_at:
          type: string
          format: date-time
          readOnly: true
        last_used_at:
          type: string
          format: date-time
          nullable: true
        revoked:
          type: boolean
        revoked_at:
          type: string
          format: date-time
          nullable: true
      required:
      - created_at
      - id
      - name
      - prefix
      - revoked
    TokenRequestRequest:
      type: object
      properties:
        username:
          type: string
          minLength: 1
          maxLength: 150
        password:
          type: string
          minLength: 1
          maxLength: 4096
        name:
          type: string
          minLength: 1
          description: What the token is for (a machine, a script).
          maxLength: 100
      required:
      - name
      - password
      - username
    VectorItems:
      type: object
      properties:
        default:
          type: array
          items:
            type: string
        rec:
          type: array
          items:
            type: string
      required:
      - default
      - rec
    VerdictEnum:
      enum:
      - consistent
      - inconsistent
      - unchecked
      type: string
      description: |-
        * `consistent` - consistent
        * `inconsistent` - inconsistent
        * `unchecked` - unchecked
    Version:
      type: object
      properties:
        number:
          type: integer
        original_name:
          type: string
          maxLength: 255
        author_name:
          type: string
          description: Kept if the account goes away.
          maxLength: 150
        created_at:
          type: string
          format: date-time
          readOnly: true
        sha256:
          type: string
          maxLength: 64
        size:
          type: integer
          description: Bytes.
        justification:
          type: string
        rows:
          type: integer
          description: Records the engine read from the file.
        summary:
          description: What the file holds (counts, spans).
        diff:
          nullable: true
          description: Against the previous version.
        download_url:
          type: string
          readOnly: true
        rescoring:
          allOf:
          - $ref: '#/components/schemas/RescoringRef'
          nullable: true
          readOnly: true
      required:
      - author_name
      - created_at
      - diff
      - download_url
      - number
      - original_name
      - rescoring
      - rows
      - sha256
      - size
      - summary
    VersionRef:
      type: object
      properties:
        series:
          type: integer
        number:
          type: integer
        label:
          type: string
      required:
      - label
      - number
      - series
  securitySchemes:
    cookieAuth:
      type: apiKey
      in: cookie
      name: sessionid
    tokenAuth:
      type: apiKey
      in: header
      name: Authorization
      description: '`Token <key>`: a personal API token made on /accounts/profile/.'
