; =====================================================================
; uart_echo.asm -- USART echo with upper-casing, 9600 baud 8N1
;                  PIC16F877A, 20 MHz crystal (HS)
;
; At reset the firmware sends "READY\r\n", then echoes every byte it
; receives; the letters a..z come back as A..Z, everything else unchanged.
;
; Baud rate (DS39582 section 10.1, asynchronous mode):
;   BRGH = 1: baud = Fosc / (16 * (SPBRG + 1))
;   SPBRG = 20,000,000 / (16 * 9600) - 1 = 129.2  ->  129
;   actual = 20,000,000 / (16 * 130) = 9,615.4 baud
;   error  = (9,615.4 - 9,600) / 9,600 = +0.16 %
;   (BRGH = 0 would give SPBRG = 32, 9,469.7 baud, -1.36 %.)
;
; Pins
;   RC6/TX -> terminal RX,  RC7/RX <- terminal TX
;   (TRISC<7:6> = 1 as the datasheet asks; the USART takes the pins over.)
;
; Receive errors:
;   OERR (overrun, the 2-byte FIFO was full): reception stops until CREN is
;        cleared; clearing and setting CREN restarts the receiver (and
;        clears OERR). The bytes still in the FIFO are then read normally.
;   FERR (framing error, stop bit read as 0): belongs to the byte at the top
;        of the FIFO, so it is tested before RCREG is read; that byte is read
;        (which pops it and updates FERR) and thrown away.
;
; No interrupts; the main loop polls RCIF and TXIF.
; =====================================================================

        list    p=16f877a
        #include <p16f877a.inc>
        errorlevel -302         ; "register not in bank 0" (TRISC, TXSTA, SPBRG)

        __CONFIG _HS_OSC & _WDT_OFF & _PWRTE_OFF & _BODEN_OFF & _LVP_OFF & _CP_OFF & _CPD_OFF & _DEBUG_OFF & _WRT_OFF

BAUD_DIV equ    .129            ; SPBRG for 9600 baud at 20 MHz with BRGH = 1

; ---------------------------------------------------------------------
; RAM (bank 0)
; ---------------------------------------------------------------------
        cblock  0x20
        char                    ; the byte being processed
        idx                     ; index into the message table
        endc

; ---------------------------------------------------------------------
; Reset vector (no interrupts are used)
; ---------------------------------------------------------------------
        org     0x0000
        goto    main

; ---------------------------------------------------------------------
; msg_char: W = index -> W = character of "READY\r\n", 0 at the end.
; A computed goto: PCLATH gets the high byte of the table address (plus
; the carry out of the low byte) so that the table may sit anywhere.
; ---------------------------------------------------------------------
        org     0x0004
msg_char:
        movwf   idx
        movlw   HIGH msg_tbl
        movwf   PCLATH
        movf    idx,w
        addlw   LOW msg_tbl
        btfsc   STATUS,C
        incf    PCLATH,f        ; the table crosses a 256-word boundary
        movwf   PCL             ; jump to msg_tbl + index
msg_tbl:
        dt      "READY\r\n", 0

; ---------------------------------------------------------------------
; putc: send W. Waits while TXREG is still full (TXIF = 0).
; ---------------------------------------------------------------------
putc:
        btfss   PIR1,TXIF       ; TXREG empty?
        goto    putc
        movwf   TXREG
        return

; ---------------------------------------------------------------------
; Set-up
; ---------------------------------------------------------------------
main:
        bsf     STATUS,RP0      ; bank 1
        movlw   b'11000000'     ; RC7/RX and RC6/TX: TRIS = 1 (USART pins)
        movwf   TRISC
        movlw   BAUD_DIV
        movwf   SPBRG
        movlw   (1<<TXEN)|(1<<BRGH) ; async 8-bit, transmitter on, high speed
        movwf   TXSTA
        bcf     STATUS,RP0      ; bank 0
        movlw   (1<<SPEN)|(1<<CREN) ; serial port on, continuous receive
        movwf   RCSTA

        ; -- "READY\r\n" --
        clrf    char            ; char = index here
banner:
        movf    char,w
        call    msg_char
        clrf    PCLATH          ; back to page 0 after the table jump
        iorlw   0               ; end of the string?
        btfsc   STATUS,Z
        goto    echo
        call    putc
        incf    char,f
        goto    banner

; ---------------------------------------------------------------------
; Main loop: wait for a byte, check errors, upper-case, echo.
; ---------------------------------------------------------------------
echo:
        btfsc   RCSTA,OERR      ; overrun?
        goto    overrun
        btfss   PIR1,RCIF       ; a byte in the FIFO?
        goto    echo

        btfsc   RCSTA,FERR      ; framing error on this byte?
        goto    framing
        movf    RCREG,w         ; pop the byte (clears RCIF when FIFO empty)
        movwf   char

        ; if 'a' <= char <= 'z' then char -= 0x20
        movlw   'a'
        subwf   char,w          ; W = char - 'a'; C = 1 when char >= 'a'
        btfss   STATUS,C
        goto    send
        movlw   'z' + 1
        subwf   char,w          ; C = 1 when char >= 'z' + 1
        btfsc   STATUS,C
        goto    send
        movlw   'a' - 'A'       ; 0x20
        subwf   char,f          ; lower -> upper case
send:
        movf    char,w
        call    putc
        goto    echo

overrun:
        bcf     RCSTA,CREN      ; clearing CREN clears OERR ...
        bsf     RCSTA,CREN      ; ... and restarts the receiver
        goto    echo

framing:
        movf    RCREG,w         ; read and discard the bad byte
        goto    echo

        end
