// The translation unit that owns biomorph's precompiled library headers (cmake/BiomorphPch.cmake).
