/* The plain case of numeric tables (scoring/engine/readers/fast.py) parsed in C.

   parse(data, start, line, allowed, max_line) -> (values, lines, rows, ncols) or None

   data: a bytes-like object; the body is data[start:], whose first line is file line
   `line + 1` (the header, if any, is judged in Python before). The body holds only ASCII
   decimals -?D+(.D*)? separated by spaces, tabs and/or commas (never two commas with only
   blanks between, never a comma first on a line), one record a line, the same count of
   fields on every line that has any (a count in `allowed`), lines ending in "\n" or "\r\n",
   each at most `max_line` bytes with its line end. values: a bytearray of rows * ncols
   float64 (row-major), lines: a bytearray of rows int64, each row's 1-based file line.
   None: anything else (the exact path reads the file and names what is wrong).

   Exactness: a field's digits, the point left out, are an integer m with f of them after the
   point (trailing zeros of the fraction dropped when m would pass 2^53 with them). When
   m < 2^53 and f <= 22, m and 10^f are exact doubles and one IEEE division gives the
   correctly rounded m / 10^f, the value strtod (and numpy's reader) gives. Anything larger
   returns None: never an approximation.

   Hostile bytes: every read is checked against the buffer's length, counts stay below it,
   and the output is allocated once from a bound on the rows computed first (a row of ncols
   fields takes at least 2 * ncols bytes). The GIL is released while the bytes are read. */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <float.h>
#include <stdint.h>
#include <string.h>

/* The division must be one rounding to double: with extended intermediates (x87) the
   result could be rounded twice. Such a build fails here and the pure path is used. */
#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
#error "the plain parser needs double arithmetic without extended precision"
#endif

#define EXACT_MANTISSA (UINT64_C(1) << 53)
#define MAX_FRACTION 22

static const double POWERS[MAX_FRACTION + 1] = {
    1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
};

static int is_digit(unsigned char c) { return c >= '0' && c <= '9'; }
static int is_number_byte(unsigned char c) { return is_digit(c) || c == '-' || c == '.'; }

/* The count of fields (runs of number bytes) on the first line of the body that has any,
   and the count of '\n' in the body: what the output's size is bounded from. Nothing is
   checked here but the lengths; the parse checks every byte again. */
static void survey(const unsigned char *p, Py_ssize_t n, Py_ssize_t pos, Py_ssize_t *fields,
                   Py_ssize_t *newlines) {
    Py_ssize_t count = 0, lines = 0;
    int in_field = 0;
    for (; pos < n; pos++) {
        unsigned char c = p[pos];
        if (c == '\n') {
            if (count) {
                break;
            }
            in_field = 0;
            continue;
        }
        int number = is_number_byte(c);
        count += number && !in_field;
        in_field = number;
    }
    for (; pos < n; pos++) {
        const unsigned char *next = memchr(p + pos, '\n', (size_t)(n - pos));
        if (next == NULL) {
            break;
        }
        lines++;
        pos = next - p;
    }
    *fields = count;
    *newlines = lines;
}

typedef struct {
    const unsigned char *p;
    Py_ssize_t n;
    Py_ssize_t start;
    int64_t line;      /* lines before the body's first */
    Py_ssize_t ncols;
    Py_ssize_t max_line;
    Py_ssize_t capacity; /* rows the output holds */
    double *values;
    int64_t *lines;
    Py_ssize_t rows;     /* out: rows parsed */
} Parse;

/* (2^53 - 1) / 10^k: a mantissa above it times 10^k is past the exact range. */
static const uint64_t LIMITS[9] = {
    UINT64_C(9007199254740991), UINT64_C(900719925474099), UINT64_C(90071992547409),
    UINT64_C(9007199254740),    UINT64_C(900719925474),    UINT64_C(90071992547),
    UINT64_C(9007199254),       UINT64_C(900719925),       UINT64_C(90071992),
};
static const uint64_t TENS[9] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000};

#if (defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ && \
     (defined(__GNUC__) || defined(__clang__)))
#define SWAR 1
/* The count of leading digit bytes (0-8) of the 8 bytes at p, and their integer in *value.
   A byte b is a digit when its high half is 3 and b + 6's is too; b + 6 carries into the next
   byte only from a byte that is not a digit, after which nothing is read. */
static int eight_digits(const unsigned char *p, uint64_t *value) {
    uint64_t word;
    memcpy(&word, p, 8); /* little-endian: the first byte is the word's least significant */
    const uint64_t high = UINT64_C(0xF0F0F0F0F0F0F0F0), threes = UINT64_C(0x3030303030303030);
    uint64_t other = ((word & high) ^ threes) | (((word + UINT64_C(0x0606060606060606)) & high) ^ threes);
    int count = other ? __builtin_ctzll(other) >> 3 : 8;
    if (count == 0) {
        return 0;
    }
    /* The digits to the word's top: the first is then the most significant of 8, under
       8 - count zeros. Each step joins neighbouring groups with one multiply and a shift. */
    word = (word << (8 * (8 - count))) & UINT64_C(0x0F0F0F0F0F0F0F0F);
    word = ((word * (10 * 256 + 1)) >> 8) & UINT64_C(0x00FF00FF00FF00FF);
    word = ((word * (100 * 65536 + 1)) >> 16) & UINT64_C(0x0000FFFF0000FFFF);
    *value = (word * (10000 * (UINT64_C(1) << 32) + 1)) >> 32;
    return count;
}
#endif

/* A run of digits from p[*pos] joined to *mantissa, their count added to *count; 0 when the
   mantissa reaches 2^53. */
static int read_digits(const unsigned char *p, Py_ssize_t n, Py_ssize_t *pos, uint64_t *mantissa,
                       Py_ssize_t *count) {
    Py_ssize_t i = *pos;
    for (;;) {
        uint64_t value = 0;
        int k = 0;
#ifdef SWAR
        if (i + 8 <= n) {
            k = eight_digits(p + i, &value);
        } else
#endif
        {
            while (k < 8 && i + k < n && is_digit(p[i + k])) {
                value = value * 10 + (uint64_t)(p[i + k] - '0');
                k++;
            }
        }
        if (k == 0) {
            break;
        }
        if (*mantissa > LIMITS[k]) {
            return 0; /* the product would pass 2^53 (or wrap around) */
        }
        *mantissa = *mantissa * TENS[k] + value;
        if (*mantissa >= EXACT_MANTISSA) {
            return 0;
        }
        i += k;
        *count += k;
        if (k < 8) {
            break;
        }
    }
    *pos = i;
    return 1;
}

/* A fraction past 2^53 read again without its trailing zeros, which do not change the value
   (`1223134363.3052900000`, as printed with ten decimals, is m = 122313436330529 over
   10^5): from p[start] on, *mantissa then `whole` joined to the digits up to the last that is
   not 0, *count their number, *pos the end of the digits; 0 when even those pass 2^53. */
static int without_trailing_zeros(const unsigned char *p, Py_ssize_t n, Py_ssize_t start,
                                  Py_ssize_t *pos, uint64_t whole, uint64_t *mantissa,
                                  Py_ssize_t *count) {
    Py_ssize_t end = start, last;
    while (end < n && is_digit(p[end])) {
        end++;
    }
    for (last = end; last > start && p[last - 1] == '0'; last--) {
    }
    *mantissa = whole;
    *count = 0;
    for (Py_ssize_t i = start; i < last; i++) {
        if (*mantissa > LIMITS[1]) {
            return 0;
        }
        *mantissa = *mantissa * 10 + (uint64_t)(p[i] - '0');
        if (*mantissa >= EXACT_MANTISSA) {
            return 0;
        }
        ++*count;
    }
    *pos = end;
    return 1;
}

/* One field from p[*pos] (a number byte): its value into *value; 0 when it is not a plain
   decimal that a double holds exactly. */
static int parse_field(const unsigned char *p, Py_ssize_t n, Py_ssize_t *pos, double *value) {
    Py_ssize_t i = *pos;
    int negative = p[i] == '-';
    Py_ssize_t whole = 0, fraction = 0; /* counts of digits: a run of zeros may be long */
    uint64_t mantissa = 0;
    i += negative;
    if (!read_digits(p, n, &i, &mantissa, &whole) || whole == 0) {
        return 0; /* `-`, `.5`, `-.5`: no digit before the point */
    }
    if (i < n && p[i] == '.') {
        i++;
        uint64_t whole_mantissa = mantissa;
        Py_ssize_t fraction_start = i;
        if (!read_digits(p, n, &i, &mantissa, &fraction) &&
            !without_trailing_zeros(p, n, fraction_start, &i, whole_mantissa, &mantissa,
                                    &fraction)) {
            return 0;
        }
        if (fraction > MAX_FRACTION) {
            return 0;
        }
    }
    if (i < n && is_number_byte(p[i])) {
        return 0; /* `4-5`, `1.2.3` */
    }
    double result = (double)mantissa / POWERS[fraction];
    *value = negative ? -result : result; /* `-0` is -0.0, as strtod's */
    *pos = i;
    return 1;
}

/* The body's rows into the output; 0 when it is not the plain case. */
static int parse_body(Parse *s) {
    const unsigned char *p = s->p;
    const Py_ssize_t n = s->n;
    Py_ssize_t pos = s->start;
    int64_t line = s->line;
    Py_ssize_t rows = 0;
    while (pos < n) {
        Py_ssize_t line_start = pos, fields = 0;
        int after_comma = 1; /* the line's start counts as one: no comma first on a line */
        double *row = s->values + rows * s->ncols;
        line++;
        while (pos < n) {
            unsigned char c = p[pos];
            if (is_number_byte(c)) {
                if (fields == s->ncols || rows == s->capacity) {
                    return 0; /* another count of fields */
                }
                if (!parse_field(p, n, &pos, &row[fields])) {
                    return 0;
                }
                fields++;
                after_comma = 0;
            } else if (c == ' ' || c == '\t') {
                pos++;
            } else if (c == ',') {
                if (after_comma) {
                    return 0; /* an empty field */
                }
                after_comma = 1;
                pos++;
            } else if (c == '\n') {
                pos++;
                break;
            } else if (c == '\r') {
                if (pos + 1 >= n || p[pos + 1] != '\n') {
                    return 0; /* a carriage return alone */
                }
                pos += 2;
                break;
            } else {
                return 0; /* another character: the exact path says which */
            }
        }
        /* A last line without its line end is measured as if it had one. */
        Py_ssize_t length = pos - line_start + (p[pos - 1] != '\n');
        if (length > s->max_line) {
            return 0;
        }
        if (fields) {
            if (fields != s->ncols) {
                return 0;
            }
            s->lines[rows] = line;
            rows++;
        }
    }
    s->rows = rows;
    return rows > 0;
}

static PyObject *plain_parse(PyObject *Py_UNUSED(module), PyObject *args) {
    Py_buffer buffer;
    Py_ssize_t start, max_line;
    long long line;
    PyObject *allowed;
    if (!PyArg_ParseTuple(args, "y*nLOn", &buffer, &start, &line, &allowed, &max_line)) {
        return NULL;
    }
    PyObject *result = NULL;
    PyObject *values = NULL, *lines = NULL;
    Parse s = {buffer.buf, buffer.len, start, line, 0, max_line, 0, NULL, NULL, 0};
    /* 8 bytes of output per byte of input at most (below): its size must not overflow. */
    if (start < 0 || start > s.n || line < 0 || s.n > PY_SSIZE_T_MAX / 16) {
        goto none;
    }
    Py_ssize_t fields, newlines;
    Py_BEGIN_ALLOW_THREADS
    survey(s.p, s.n, start, &fields, &newlines);
    Py_END_ALLOW_THREADS
    if (fields == 0) {
        goto none;
    }
    PyObject *count = PyLong_FromSsize_t(fields);
    if (count == NULL) {
        goto done;
    }
    int known = PySequence_Contains(allowed, count);
    Py_DECREF(count);
    if (known < 0) {
        goto done;
    }
    if (!known) {
        goto none;
    }
    s.ncols = fields;
    /* Each row is on a line of its own, and takes ncols digits and ncols separators or line
       ends (the last line may lack its end): rows <= newlines + 1 and
       rows <= (body bytes + 1) / (2 * ncols), so the values take at most 4 bytes a byte. */
    s.capacity = (s.n - start + 1) / (2 * fields);
    if (newlines + 1 < s.capacity) {
        s.capacity = newlines + 1;
    }
    if (s.capacity == 0) {
        goto none;
    }
    values = PyByteArray_FromStringAndSize(NULL, s.capacity * fields * (Py_ssize_t)sizeof(double));
    lines = PyByteArray_FromStringAndSize(NULL, s.capacity * (Py_ssize_t)sizeof(int64_t));
    if (values == NULL || lines == NULL) {
        goto done;
    }
    s.values = (double *)PyByteArray_AS_STRING(values);
    s.lines = (int64_t *)PyByteArray_AS_STRING(lines);
    int plain;
    Py_BEGIN_ALLOW_THREADS
    plain = parse_body(&s);
    Py_END_ALLOW_THREADS
    if (!plain) {
        goto none;
    }
    if (PyByteArray_Resize(values, s.rows * s.ncols * (Py_ssize_t)sizeof(double)) < 0 ||
        PyByteArray_Resize(lines, s.rows * (Py_ssize_t)sizeof(int64_t)) < 0) {
        goto done;
    }
    result = Py_BuildValue("OOnn", values, lines, s.rows, s.ncols);
    goto done;
none:
    result = Py_NewRef(Py_None);
done:
    Py_XDECREF(values);
    Py_XDECREF(lines);
    PyBuffer_Release(&buffer);
    return result;
}

static PyMethodDef plain_methods[] = {
    {"parse", plain_parse, METH_VARARGS,
     "parse(data, start, line, allowed, max_line) -> (values, lines, rows, ncols) or None"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef plain_module = {
    PyModuleDef_HEAD_INIT, "_plain", "The plain case of numeric tables, parsed in C.", -1,
    plain_methods,
};

PyMODINIT_FUNC PyInit__plain(void) { return PyModule_Create(&plain_module); }
