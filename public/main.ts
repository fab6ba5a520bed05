import '../src/app/main.ts';
